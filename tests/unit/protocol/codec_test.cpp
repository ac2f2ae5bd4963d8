// Per-message encode/decode: physical values survive the round trip to within half a resolution step, the wire
// layout is the one the DBC describes, and every refusal path returns its status.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "softjoint/protocol/messages.hpp"

namespace sp = softjoint::protocol;
using sp::CanFrame;
using sp::DecodeStatus;
using sp::EncodeStatus;

namespace {

constexpr uint8_t kNode = 7;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

template <typename Msg>
Msg round_trip(const Msg& in, uint8_t node = kNode) {
  CanFrame frame;
  EXPECT_EQ(sp::encode(node, in, &frame), EncodeStatus::kOk);
  EXPECT_EQ(frame.id, sp::make_id(node, Msg::kCommand));
  EXPECT_EQ(frame.dlc, 8);
  Msg out;
  EXPECT_EQ(sp::decode(frame, node, &out), DecodeStatus::kOk);
  return out;
}

}  // namespace

TEST(ProtocolCodec, HeartbeatRoundTrips) {
  sp::Heartbeat in;
  in.state = sp::JointState::kFault;
  in.mode = sp::ControlMode::kDirectPressure;
  in.error_bits = sp::error_bit::kOverPressure | sp::error_bit::kInvalidParameters | 0x80000000u;
  in.loop_overrun = true;
  in.counter = 255;
  const sp::Heartbeat out = round_trip(in);
  EXPECT_EQ(out.state, in.state);
  EXPECT_EQ(out.mode, in.mode);
  EXPECT_EQ(out.error_bits, in.error_bits);
  EXPECT_TRUE(out.loop_overrun);
  EXPECT_EQ(out.counter, 255);
}

TEST(ProtocolCodec, EmptyMessagesRoundTrip) {
  CanFrame frame;
  ASSERT_EQ(sp::encode(kNode, sp::EmergencyStop{}, &frame), EncodeStatus::kOk);
  for (uint8_t b : frame.data) EXPECT_EQ(b, 0);
  sp::EmergencyStop stop;
  EXPECT_EQ(sp::decode(frame, kNode, &stop), DecodeStatus::kOk);
  ASSERT_EQ(sp::encode(kNode, sp::VersionRequest{}, &frame), EncodeStatus::kOk);
  sp::VersionRequest query;
  EXPECT_EQ(sp::decode(frame, kNode, &query), DecodeStatus::kOk);
  EXPECT_EQ(sp::decode(frame, kNode, &stop), DecodeStatus::kWrongMessage);
}

TEST(ProtocolCodec, OperatorHeartbeatRoundTrips) {
  sp::OperatorHeartbeat in;
  in.counter = 200;
  EXPECT_EQ(round_trip(in).counter, 200);
}

TEST(ProtocolCodec, CommandsRoundTrip) {
  sp::ArmRequest arm;
  arm.action = sp::ArmAction::kClearFaults;
  EXPECT_EQ(round_trip(arm).action, sp::ArmAction::kClearFaults);
  sp::SetMode mode;
  mode.mode = sp::ControlMode::kBaseline;
  EXPECT_EQ(round_trip(mode).mode, sp::ControlMode::kBaseline);
}

TEST(ProtocolCodec, SetpointRoundTripsWithinHalfAStep) {
  sp::Setpoint in;
  in.theta_goal_rad = -0.523598776f;  // -30 deg
  in.stiffness_pressure_kPa = 68.9476f;  // 10 psig
  const sp::Setpoint out = round_trip(in);
  EXPECT_NEAR(out.theta_goal_rad, in.theta_goal_rad, 0.5e-4 + 1e-7);
  EXPECT_NEAR(out.stiffness_pressure_kPa, in.stiffness_pressure_kPa, 0.005 + 1e-5);
  // The extremes of the range are representable.
  in.theta_goal_rad = 3.1416f;
  in.stiffness_pressure_kPa = 300.0f;
  EXPECT_NEAR(round_trip(in).theta_goal_rad, 3.1416f, 1e-6);
  EXPECT_NEAR(round_trip(in).stiffness_pressure_kPa, 300.0f, 1e-4);
}

TEST(ProtocolCodec, SetpointWireLayoutIsLittleEndianScaled) {
  sp::Setpoint in;
  in.theta_goal_rad = -1.0f;             // raw -10000 = 0xFFFFD8F0
  in.stiffness_pressure_kPa = 100.0f;    // raw 10000 = 0x00002710
  CanFrame frame;
  ASSERT_EQ(sp::encode(1, in, &frame), EncodeStatus::kOk);
  EXPECT_EQ(frame.id, 0x025u);  // node 1 << 5 | 5
  const uint8_t expected[8] = {0xF0, 0xD8, 0xFF, 0xFF, 0x10, 0x27, 0x00, 0x00};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(frame.data[i], expected[i]) << i;
}

TEST(ProtocolCodec, DirectPressureRoundTrips) {
  sp::DirectPressure in;
  in.pressure_d0_kPa = 137.9f;
  in.pressure_d1_kPa = 0.0f;
  const sp::DirectPressure out = round_trip(in);
  EXPECT_NEAR(out.pressure_d0_kPa, 137.9f, 0.005 + 1e-5);
  EXPECT_EQ(out.pressure_d1_kPa, 0.0f);
}

TEST(ProtocolCodec, TelemetryRoundTrips) {
  sp::TelemetryState state;
  state.theta_rad = 1.0995574f;
  state.thetadot_rad_per_s = -12.345f;
  state.pressure_0_kPa = 137.89f;
  state.pressure_1_kPa = -3.21f;
  const sp::TelemetryState s = round_trip(state);
  EXPECT_NEAR(s.theta_rad, state.theta_rad, 0.5e-4 + 1e-7);
  EXPECT_NEAR(s.thetadot_rad_per_s, state.thetadot_rad_per_s, 0.5e-3 + 1e-6);
  EXPECT_NEAR(s.pressure_0_kPa, state.pressure_0_kPa, 0.005 + 1e-5);
  EXPECT_NEAR(s.pressure_1_kPa, state.pressure_1_kPa, 0.005 + 1e-5);

  sp::TelemetryControl control;
  control.pressure_d0_kPa = 12.5f;
  control.pressure_d1_kPa = 99.99f;
  control.mpc_status = sp::MpcStatus::kIterationCap;
  control.mpc_iterations = 42;
  control.solve_time_s = 0.000873f;
  const sp::TelemetryControl c = round_trip(control);
  EXPECT_NEAR(c.pressure_d0_kPa, 12.5f, 1e-5);
  EXPECT_NEAR(c.pressure_d1_kPa, 99.99f, 0.005 + 1e-5);
  EXPECT_EQ(c.mpc_status, sp::MpcStatus::kIterationCap);
  EXPECT_EQ(c.mpc_iterations, 42);
  EXPECT_NEAR(c.solve_time_s, 0.000873f, 0.5e-6 + 1e-9);
}

TEST(ProtocolCodec, VersionAndParamsRoundTrip) {
  sp::VersionReply version;
  version.protocol_major = sp::kProtocolVersionMajor;
  version.protocol_minor = sp::kProtocolVersionMinor;
  version.firmware_major = 3;
  version.firmware_minor = 14;
  version.firmware_patch = 250;
  version.param_schema = 65535;
  const sp::VersionReply v = round_trip(version);
  EXPECT_EQ(v.protocol_major, sp::kProtocolVersionMajor);
  EXPECT_EQ(v.protocol_minor, sp::kProtocolVersionMinor);
  EXPECT_EQ(v.firmware_major, 3);
  EXPECT_EQ(v.firmware_minor, 14);
  EXPECT_EQ(v.firmware_patch, 250);
  EXPECT_EQ(v.param_schema, 65535);

  sp::ParamRequest request;
  request.op = sp::ParamOp::kSet;
  request.param_id = 40;
  request.value = -37.25f;
  const sp::ParamRequest r = round_trip(request);
  EXPECT_EQ(r.op, sp::ParamOp::kSet);
  EXPECT_EQ(r.param_id, 40);
  EXPECT_EQ(r.value, -37.25f);  // float32 on the wire: exact

  sp::ParamResponse response;
  response.op = sp::ParamOp::kGet;
  response.param_id = 65535;
  response.status = sp::ParamStatus::kBusyArmed;
  response.value = 1e-7f;
  const sp::ParamResponse p = round_trip(response);
  EXPECT_EQ(p.op, sp::ParamOp::kGet);
  EXPECT_EQ(p.param_id, 65535);
  EXPECT_EQ(p.status, sp::ParamStatus::kBusyArmed);
  EXPECT_EQ(p.value, 1e-7f);
}

TEST(ProtocolCodec, PlantBusMessagesAreBitExact) {
  sp::ValveCommand valves;
  valves.valve_0 = 0.123456789f;
  valves.valve_1 = -1.0f;
  const sp::ValveCommand v = round_trip(valves);
  EXPECT_EQ(v.valve_0, valves.valve_0);
  EXPECT_EQ(v.valve_1, valves.valve_1);

  sp::PressureSample pressure;
  pressure.pressure_0_kPa = 101.32501f;
  pressure.pressure_1_kPa = -0.0f;
  const sp::PressureSample p = round_trip(pressure);
  EXPECT_EQ(p.pressure_0_kPa, pressure.pressure_0_kPa);
  EXPECT_TRUE(std::signbit(p.pressure_1_kPa));

  sp::ImuAccel accel;
  accel.accel_x_m_per_s2 = -9.80665f;
  accel.accel_y_m_per_s2 = 3.0e-3f;
  const sp::ImuAccel a = round_trip(accel);
  EXPECT_EQ(a.accel_x_m_per_s2, accel.accel_x_m_per_s2);
  EXPECT_EQ(a.accel_y_m_per_s2, accel.accel_y_m_per_s2);

  sp::ImuGyro gyro;
  gyro.gyro_z_rad_per_s = 7.77e-5f;
  EXPECT_EQ(round_trip(gyro).gyro_z_rad_per_s, gyro.gyro_z_rad_per_s);

  sp::LockstepTick tick;
  tick.sequence = 0xFFFFFFFFu;
  tick.time_us = 123456789u;
  const sp::LockstepTick t = round_trip(tick);
  EXPECT_EQ(t.sequence, tick.sequence);
  EXPECT_EQ(t.time_us, tick.time_us);
}

// Issue 13, defect 4: 027#E803FF7F0000002C (telemetry_state of node 7, angular velocity raw 32767) decoded to
// 32.7670021f, which the encoder refused (its maximum 32.767f is one float step lower). Every accepted frame must
// re-encode to the same bits, at both rails of every scaled signal.
TEST(ProtocolCodec, ValuesDecodedAtTheRailsReencode) {
  CanFrame frame;
  frame.id = 0x027;
  frame.dlc = 8;
  const uint8_t bytes[8] = {0xE8, 0x03, 0xFF, 0x7F, 0x00, 0x00, 0x00, 0x2C};
  for (int i = 0; i < 8; ++i) frame.data[i] = bytes[i];
  sp::Message m;
  ASSERT_EQ(sp::decode(frame, &m), DecodeStatus::kOk);
  ASSERT_EQ(m.kind, sp::MessageKind::kTelemetryState);
  EXPECT_GT(m.telemetry_state.thetadot_rad_per_s, 32.767f);
  CanFrame again;
  ASSERT_EQ(sp::encode(m, &again), EncodeStatus::kOk);
  EXPECT_EQ(again.id, frame.id);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(again.data[i], frame.data[i]) << "byte " << i;
  // All four signals at raw +32767 and at raw -32768.
  for (const uint8_t hi : {uint8_t{0x7F}, uint8_t{0x80}}) {
    const uint8_t lo = hi == 0x7F ? 0xFF : 0x00;
    for (int i = 0; i < 8; i += 2) {
      frame.data[i] = lo;
      frame.data[i + 1] = hi;
    }
    ASSERT_EQ(sp::decode(frame, &m), DecodeStatus::kOk);
    ASSERT_EQ(sp::encode(m, &again), EncodeStatus::kOk);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(again.data[i], frame.data[i]) << "byte " << i;
  }
}

TEST(ProtocolCodec, EncodeRefusesBadInput) {
  CanFrame frame;
  sp::Setpoint setpoint;
  EXPECT_EQ(sp::encode(0, setpoint, &frame), EncodeStatus::kBadNode);
  EXPECT_EQ(sp::encode(56, setpoint, &frame), EncodeStatus::kBadNode);  // would be id 0x705
  EXPECT_EQ(sp::encode(sp::kNodeMax, setpoint, &frame), EncodeStatus::kOk);
  EXPECT_LT(frame.id, sp::kReservedIdFrom);
  EXPECT_EQ(sp::encode(kNode, setpoint, nullptr), EncodeStatus::kNullOutput);

  setpoint.theta_goal_rad = kNaN;
  EXPECT_EQ(sp::encode(kNode, setpoint, &frame), EncodeStatus::kNotANumber);
  setpoint.theta_goal_rad = -kInf;
  EXPECT_EQ(sp::encode(kNode, setpoint, &frame), EncodeStatus::kNotANumber);
  setpoint.theta_goal_rad = 3.2f;
  EXPECT_EQ(sp::encode(kNode, setpoint, &frame), EncodeStatus::kOutOfRange);
  setpoint.theta_goal_rad = 0.0f;
  setpoint.stiffness_pressure_kPa = -0.01f;
  EXPECT_EQ(sp::encode(kNode, setpoint, &frame), EncodeStatus::kOutOfRange);

  sp::ValveCommand valves;
  valves.valve_1 = 1.0001f;
  EXPECT_EQ(sp::encode(kNode, valves, &frame), EncodeStatus::kOutOfRange);
  valves.valve_1 = kNaN;
  EXPECT_EQ(sp::encode(kNode, valves, &frame), EncodeStatus::kNotANumber);

  sp::Heartbeat heartbeat;
  heartbeat.state = static_cast<sp::JointState>(sp::kJointStateCount);
  EXPECT_EQ(sp::encode(kNode, heartbeat, &frame), EncodeStatus::kOutOfRange);

  sp::TelemetryControl control;
  control.solve_time_s = 0.07f;  // more than the 16-bit microsecond field holds
  EXPECT_EQ(sp::encode(kNode, control, &frame), EncodeStatus::kOutOfRange);
}

TEST(ProtocolCodec, DecodeRefusesMalformedHeaders) {
  CanFrame frame;
  ASSERT_EQ(sp::encode(kNode, sp::Setpoint{}, &frame), EncodeStatus::kOk);
  sp::Setpoint out;
  out.theta_goal_rad = 1.5f;  // a sentinel: failed decodes must leave *out alone

  CanFrame bad = frame;
  bad.dlc = 7;
  EXPECT_EQ(sp::decode(bad, kNode, &out), DecodeStatus::kWrongDlc);
  bad.dlc = 15;
  EXPECT_EQ(sp::decode(bad, kNode, &out), DecodeStatus::kWrongDlc);
  for (uint32_t id : {0x000u, 0x700u, 0x705u, 0x7FFu, 0x800u, 0x1FFFFFFFu}) {
    bad = frame;
    bad.id = id;
    EXPECT_EQ(sp::decode(bad, kNode, &out), DecodeStatus::kReservedId) << id;
  }
  bad = frame;
  bad.id = 0x005;  // node 0
  EXPECT_EQ(sp::decode(bad, sp::kAnyNode, &out), DecodeStatus::kUnknownId);
  bad.id = sp::make_id(kNode, 0x1F);  // no such command
  EXPECT_EQ(sp::decode(bad, kNode, &out), DecodeStatus::kUnknownId);
  bad.id = sp::make_id(kNode, sp::Heartbeat::kCommand);
  EXPECT_EQ(sp::decode(bad, kNode, &out), DecodeStatus::kWrongMessage);
  EXPECT_EQ(sp::decode(frame, kNode + 1, &out), DecodeStatus::kWrongNode);
  EXPECT_EQ(sp::decode(frame, kNode, static_cast<sp::Setpoint*>(nullptr)), DecodeStatus::kNullOutput);
  EXPECT_EQ(out.theta_goal_rad, 1.5f);
  EXPECT_EQ(sp::decode(frame, sp::kAnyNode, &out), DecodeStatus::kOk);
  EXPECT_EQ(out.theta_goal_rad, 0.0f);
}

TEST(ProtocolCodec, DecodeRefusesOutOfRangeAndNaNPayloads) {
  CanFrame frame;
  ASSERT_EQ(sp::encode(kNode, sp::Setpoint{}, &frame), EncodeStatus::kOk);
  frame.data[0] = 0x40;  // raw 40000 * 1e-4 rad = 4 rad > 3.1416
  frame.data[1] = 0x9C;
  sp::Setpoint setpoint;
  EXPECT_EQ(sp::decode(frame, kNode, &setpoint), DecodeStatus::kOutOfRange);

  ASSERT_EQ(sp::encode(kNode, sp::Heartbeat{}, &frame), EncodeStatus::kOk);
  frame.data[0] = 9;  // no JointState 9
  sp::Heartbeat heartbeat;
  EXPECT_EQ(sp::decode(frame, kNode, &heartbeat), DecodeStatus::kOutOfRange);

  ASSERT_EQ(sp::encode(kNode, sp::ValveCommand{}, &frame), EncodeStatus::kOk);
  sp::ValveCommand valves;
  const uint8_t nan_bits[4] = {0x00, 0x00, 0xC0, 0x7F};  // quiet NaN, little-endian
  const uint8_t inf_bits[4] = {0x00, 0x00, 0x80, 0x7F};
  const uint8_t two_bits[4] = {0x00, 0x00, 0x00, 0x40};  // 2.0f, outside [-1, 1]
  for (int i = 0; i < 4; ++i) frame.data[4 + i] = nan_bits[i];
  EXPECT_EQ(sp::decode(frame, kNode, &valves), DecodeStatus::kNotANumber);
  for (int i = 0; i < 4; ++i) frame.data[4 + i] = inf_bits[i];
  EXPECT_EQ(sp::decode(frame, kNode, &valves), DecodeStatus::kNotANumber);
  for (int i = 0; i < 4; ++i) frame.data[4 + i] = two_bits[i];
  EXPECT_EQ(sp::decode(frame, kNode, &valves), DecodeStatus::kOutOfRange);
}

TEST(ProtocolCodec, StatusNamesAreDistinct) {
  EXPECT_STREQ(sp::to_string(EncodeStatus::kOk), "ok");
  EXPECT_STREQ(sp::to_string(EncodeStatus::kOutOfRange), "out of range");
  EXPECT_STRNE(sp::to_string(EncodeStatus::kNotANumber), sp::to_string(EncodeStatus::kBadNode));
  EXPECT_STREQ(sp::to_string(DecodeStatus::kWrongDlc), "wrong dlc");
  EXPECT_STREQ(sp::to_string(DecodeStatus::kReservedId), "reserved id");
  EXPECT_STREQ(sp::to_string(static_cast<DecodeStatus>(200)), "invalid status");
  EXPECT_STREQ(sp::to_string(static_cast<EncodeStatus>(200)), "invalid status");
}
