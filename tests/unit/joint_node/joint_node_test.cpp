#include "softjoint/joint/joint_node.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "softjoint/joint/parameter_table.hpp"

namespace softjoint::joint {
namespace {

namespace proto = protocol;
constexpr uint8_t kNode = 7;

// Bus ids of the parameter table (parameter_table.cpp) these tests use.
namespace param_id {
constexpr uint16_t kNodeId = 1, kTelemetryRateHz = 2, kCommandTimeoutS = 3, kMpcWeightQ = 10, kMpcWeightR = 11,
                   kMpcWeightS = 12, kThetaMinRad = 20, kThetaMaxRad = 21, kPressureMinKPa = 22, kPressureMaxKPa = 23,
                   kPidKp = 30, kStiffnessSlope = 40, kFirmwareBuild = 50, kExplicitSlope = 60;
}  // namespace param_id

template <typename M>
proto::CanFrame frame_of(const M& message, uint8_t node = kNode) {
  proto::CanFrame f;
  EXPECT_EQ(proto::encode(node, message, &f), proto::EncodeStatus::kOk);
  return f;
}

proto::CanFrame arm_frame(proto::ArmAction action) {
  proto::ArmRequest a;
  a.action = action;
  return frame_of(a);
}

proto::CanFrame param_frame(proto::ParamOp op, uint16_t id, float value) {
  proto::ParamRequest r;
  r.op = op;
  r.param_id = id;
  r.value = value;
  return frame_of(r);
}

class JointNodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    config_.joint.stiffness_Nm_per_rad = 25.0;
    settings_.node_id = kNode;
    settings_.telemetry_rate_hz = 0;
    settings_.firmware_build = 1234;
    ASSERT_EQ(node_.boot(config_, settings_), ConfigError::kOk);
  }

  // Sensor frames of a joint at rest at theta = 0, its bladders from 20 kPa answering their valves (100 kPa/s
  // at full command), so that the plant monitor sees healthy valves.
  void send_sensors() {
    proto::PressureSample p;
    p.pressure_0_kPa = bladder_kPa_[0];
    p.pressure_1_kPa = bladder_kPa_[1];
    proto::ImuAccel a;
    a.accel_y_m_per_s2 = 9.80665f;
    proto::ImuGyro g;
    EXPECT_EQ(node_.on_plant_frame(frame_of(p)), FrameOutcome::kAccepted);
    EXPECT_EQ(node_.on_plant_frame(frame_of(a)), FrameOutcome::kAccepted);
    EXPECT_EQ(node_.on_plant_frame(frame_of(g)), FrameOutcome::kAccepted);
  }

  // One 1 ms tick with fresh sensors; the frames the node sent are collected.
  TickOutputs tick() {
    now_us_ += 1000;
    send_sensors();
    const TickOutputs out = node_.tick(node_.take_tick_inputs(now_us_));
    for (int i = 0; i < 2; ++i) {
      bladder_kPa_[i] = std::fmin(130.0f, std::fmax(0.0f, bladder_kPa_[i] + 0.1f * out.valve_command[i]));
    }
    drain();
    return out;
  }
  void drain() {
    proto::CanFrame f;
    while (node_.pop_tx(&f)) {
      proto::Message m;
      ASSERT_EQ(proto::decode(f, proto::kAnyNode, &m), proto::DecodeStatus::kOk);
      sent_.push_back(m);
      sent_at_us_.push_back(now_us_);
    }
  }
  std::vector<proto::Message> sent_of(proto::MessageKind kind) const {
    std::vector<proto::Message> out;
    for (const auto& m : sent_) {
      if (m.kind == kind) out.push_back(m);
    }
    return out;
  }
  proto::ParamResponse param(proto::ParamOp op, uint16_t id, float value = 0.0f) {
    sent_.clear();
    EXPECT_EQ(node_.on_system_frame(param_frame(op, id, value), now_us_), FrameOutcome::kAccepted);
    drain();
    const auto replies = sent_of(proto::MessageKind::kParamResponse);
    EXPECT_EQ(replies.size(), 1u);
    return replies.empty() ? proto::ParamResponse{} : replies.back().param_response;
  }
  // The command_acks sent since sent_ was last cleared.
  std::vector<proto::CommandAck> acks() const {
    std::vector<proto::CommandAck> out;
    for (const auto& m : sent_of(proto::MessageKind::kCommandAck)) out.push_back(m.command_ack);
    return out;
  }
  // Sends one frame and returns the single command_ack it got.
  proto::CommandAck ack_of(const proto::CanFrame& f) {
    sent_.clear();
    node_.on_system_frame(f, now_us_);
    drain();
    const auto a = acks();
    EXPECT_EQ(a.size(), 1u) << "frame id 0x" << std::hex << f.id;
    return a.empty() ? proto::CommandAck{} : a.back();
  }
  proto::Heartbeat last_heartbeat() const {
    const auto hb = sent_of(proto::MessageKind::kHeartbeat);
    return hb.empty() ? proto::Heartbeat{} : hb.back().heartbeat;
  }

  ControllerConfig config_;
  JointNodeSettings settings_;
  JointController controller_;
  JointNode node_{&controller_};
  uint64_t now_us_ = 0;
  float bladder_kPa_[2] = {20.0f, 20.0f};
  std::vector<proto::Message> sent_;
  std::vector<uint64_t> sent_at_us_;
};

TEST_F(JointNodeTest, HeartbeatEvery100msWithStateAndCounter) {
  for (int i = 0; i < 1000; ++i) tick();
  const auto hb = sent_of(proto::MessageKind::kHeartbeat);
  ASSERT_EQ(hb.size(), 10u);
  std::vector<uint64_t> times;
  for (std::size_t i = 0; i < sent_.size(); ++i) {
    if (sent_[i].kind == proto::MessageKind::kHeartbeat) times.push_back(sent_at_us_[i]);
  }
  EXPECT_EQ(times.front(), 1000u);  // the first tick announces the joint
  for (std::size_t i = 1; i < times.size(); ++i) EXPECT_EQ(times[i] - times[i - 1], 100000u);
  for (std::size_t i = 0; i < hb.size(); ++i) {
    EXPECT_EQ(hb[i].heartbeat.counter, i);
    EXPECT_EQ(hb[i].heartbeat.state, proto::JointState::kIdle);
    EXPECT_EQ(hb[i].heartbeat.error_bits, 0u);
    EXPECT_FALSE(hb[i].heartbeat.loop_overrun);
  }
  EXPECT_EQ(node_.counters().ticks, 1000u);
}

TEST_F(JointNodeTest, EveryHeartbeatCarriesTheResetCauseOfTheBoot) {
  for (int i = 0; i < 250; ++i) tick();
  for (const auto& m : sent_of(proto::MessageKind::kHeartbeat)) {
    EXPECT_EQ(m.heartbeat.reset_cause, proto::ResetCause::kPowerOn);
  }
  // The board read its reset flags: the watchdog fired. The first heartbeat of the new boot says so, every one after.
  JointController controller;
  JointNode node(&controller);
  JointNodeSettings settings = settings_;
  settings.reset_cause = proto::ResetCause::kWatchdog;
  ASSERT_EQ(node.boot(config_, settings), ConfigError::kOk);
  int heartbeats = 0;
  for (uint64_t t = 1000; t <= 300000; t += 1000) {
    TickInputs in;
    in.now_us = t;
    node.tick(in);
    proto::CanFrame f;
    while (node.pop_tx(&f)) {
      proto::Message m;
      ASSERT_EQ(proto::decode(f, proto::kAnyNode, &m), proto::DecodeStatus::kOk);
      if (m.kind != proto::MessageKind::kHeartbeat) continue;
      ++heartbeats;
      EXPECT_EQ(m.heartbeat.reset_cause, proto::ResetCause::kWatchdog);
    }
  }
  EXPECT_EQ(heartbeats, 3);
}

TEST_F(JointNodeTest, HeartbeatAfterStallKeepsPeriodFromNow) {
  tick();
  now_us_ += 1000000;  // a one-second stall: one late heartbeat, not ten
  tick();
  tick();
  EXPECT_EQ(sent_of(proto::MessageKind::kHeartbeat).size(), 2u);
}

TEST_F(JointNodeTest, OverrunFlagReportedOnceInTheNextHeartbeat) {
  tick();
  node_.report_loop_timing(0.002f, true);
  for (int i = 0; i < 200; ++i) tick();
  const auto hb = sent_of(proto::MessageKind::kHeartbeat);
  ASSERT_EQ(hb.size(), 3u);
  EXPECT_FALSE(hb[0].heartbeat.loop_overrun);
  EXPECT_TRUE(hb[1].heartbeat.loop_overrun);
  EXPECT_FALSE(hb[2].heartbeat.loop_overrun);
  EXPECT_EQ(node_.counters().overruns, 1u);
}

TEST_F(JointNodeTest, ArmModeSetpointAndDisarmOverTheBus) {
  for (int i = 0; i < 10; ++i) tick();
  EXPECT_EQ(node_.on_system_frame(arm_frame(proto::ArmAction::kArm), now_us_), FrameOutcome::kAccepted);
  EXPECT_EQ(controller_.status().state, JointState::kArmed);  // the status is assembled when asked for
  tick();
  EXPECT_TRUE(controller_.state_machine().armed());
  proto::SetMode mode;
  mode.mode = proto::ControlMode::kMpc;
  EXPECT_EQ(node_.on_system_frame(frame_of(mode), now_us_), FrameOutcome::kAccepted);
  proto::Setpoint sp;
  sp.theta_goal_rad = 0.5f;
  sp.stiffness_pressure_kPa = 40.0f;
  EXPECT_EQ(node_.on_system_frame(frame_of(sp), now_us_), FrameOutcome::kAccepted);
  for (int i = 0; i < 100; ++i) tick();
  EXPECT_EQ(controller_.status().state, JointState::kClosedLoop);
  EXPECT_EQ(controller_.status().mode, ControlMode::kPositionStiffnessMpc);
  EXPECT_FLOAT_EQ(controller_.status().theta_goal_rad, 0.5f);
  EXPECT_FLOAT_EQ(controller_.status().stiffness_pressure_kPa, 40.0f);
  EXPECT_EQ(node_.on_system_frame(arm_frame(proto::ArmAction::kDisarm), now_us_), FrameOutcome::kAccepted);
  for (int i = 0; i < 100; ++i) tick();
  EXPECT_EQ(last_heartbeat().state, proto::JointState::kIdle);
  EXPECT_EQ(node_.counters().commands_accepted, 4u);
  EXPECT_EQ(node_.counters().commands_refused, 0u);
}

TEST_F(JointNodeTest, RefusedCommandIsCountedWithItsReason) {
  tick();
  proto::SetMode mode;
  mode.mode = proto::ControlMode::kMpc;
  EXPECT_EQ(node_.on_system_frame(frame_of(mode), now_us_), FrameOutcome::kRefused);
  EXPECT_EQ(node_.counters().commands_refused, 1u);
  EXPECT_EQ(node_.counters().last_command_status, CommandStatus::kRefusedNotArmed);
  EXPECT_EQ(node_.counters().last_refused_kind, proto::MessageKind::kSetMode);
  EXPECT_EQ(node_.last_outcome(), FrameOutcome::kRefused);
  // A clear_faults with nothing latched or a direct pressure above the limit is refused too, not ignored.
  proto::DirectPressure dp;
  dp.pressure_d0_kPa = 200.0f;  // inside the signal's range, above P_max
  EXPECT_EQ(node_.on_system_frame(frame_of(dp), now_us_), FrameOutcome::kRefused);
  EXPECT_EQ(node_.counters().last_command_status, CommandStatus::kRefusedOutOfRange);
}

TEST_F(JointNodeTest, GarbageFramesAreCountedAndChangeNothing) {
  tick();
  proto::CanFrame short_frame = arm_frame(proto::ArmAction::kArm);
  short_frame.dlc = 3;
  EXPECT_EQ(node_.on_system_frame(short_frame, now_us_), FrameOutcome::kMalformed);
  EXPECT_EQ(node_.counters().last_decode_status, proto::DecodeStatus::kWrongDlc);

  proto::CanFrame unknown{};
  unknown.id = proto::make_id(kNode, 0x1F);
  unknown.dlc = 8;
  EXPECT_EQ(node_.on_system_frame(unknown, now_us_), FrameOutcome::kUnknown);

  proto::CanFrame reserved = arm_frame(proto::ArmAction::kArm);
  reserved.id = 0x000;
  EXPECT_EQ(node_.on_system_frame(reserved, now_us_), FrameOutcome::kMalformed);
  reserved.id = 0x7FF;
  EXPECT_EQ(node_.on_system_frame(reserved, now_us_), FrameOutcome::kMalformed);

  proto::CanFrame bad_enum = arm_frame(proto::ArmAction::kArm);
  bad_enum.data[0] = 0xEE;
  EXPECT_EQ(node_.on_system_frame(bad_enum, now_us_), FrameOutcome::kMalformed);
  EXPECT_EQ(node_.counters().last_decode_status, proto::DecodeStatus::kOutOfRange);

  proto::CanFrame nan_value = param_frame(proto::ParamOp::kSet, param_id::kCommandTimeoutS, 1.0f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&nan_value.data[4], &nan, 4);
  EXPECT_EQ(node_.on_system_frame(nan_value, now_us_), FrameOutcome::kMalformed);
  EXPECT_EQ(node_.counters().last_decode_status, proto::DecodeStatus::kNotANumber);

  // Valid frames that are not for us.
  EXPECT_EQ(node_.on_system_frame(frame_of(proto::ArmRequest{proto::ArmAction::kArm}, 8), now_us_),
            FrameOutcome::kIgnored);
  EXPECT_EQ(node_.on_system_frame(frame_of(proto::Heartbeat{}), now_us_), FrameOutcome::kIgnored);
  EXPECT_EQ(node_.on_system_frame(frame_of(proto::ValveCommand{}), now_us_), FrameOutcome::kWrongBus);
  EXPECT_EQ(node_.on_plant_frame(arm_frame(proto::ArmAction::kArm)), FrameOutcome::kWrongBus);

  // Random bytes under every id.
  const uint32_t before_random = node_.counters().frames_received;
  uint32_t random_frames = 0;
  uint32_t x = 12345;
  for (uint32_t id = 0; id <= 0x7FF; ++id) {
    proto::CanFrame f{};
    f.id = id;
    f.dlc = static_cast<uint8_t>(id % 9);
    for (auto& b : f.data) {
      x = x * 1103515245u + 12345u;
      b = static_cast<uint8_t>(x >> 24);
    }
    if (proto::command_of(id) == proto::ArmRequest::kCommand || proto::command_of(id) == 0x02) continue;
    node_.on_system_frame(f, now_us_);
    node_.on_plant_frame(f);
    ++random_frames;
  }
  const JointNodeCounters& c = node_.counters();
  EXPECT_GE(c.malformed_frames, 5u);
  EXPECT_GE(c.unknown_frames, 1u);
  // Every frame lands in exactly one outcome counter or was a stored plant sample / answered request.
  EXPECT_LE(c.ignored_frames + c.malformed_frames + c.unknown_frames + c.wrong_bus_frames, c.frames_received);
  EXPECT_EQ(c.frames_received, before_random + 2u * random_frames);
  for (int i = 0; i < 10; ++i) tick();
  EXPECT_FALSE(controller_.state_machine().armed());
}

TEST_F(JointNodeTest, EmergencyStopLatchesAndHeartbeatShowsTheBit) {
  tick();
  node_.on_system_frame(arm_frame(proto::ArmAction::kArm), now_us_);
  tick();
  EXPECT_EQ(node_.on_system_frame(frame_of(proto::EmergencyStop{}), now_us_), FrameOutcome::kAccepted);
  const TickOutputs out = tick();
  EXPECT_FLOAT_EQ(out.valve_command[0], -1.0f);
  EXPECT_FLOAT_EQ(out.valve_command[1], -1.0f);
  for (int i = 0; i < 100; ++i) tick();
  EXPECT_EQ(last_heartbeat().state, proto::JointState::kFault);
  EXPECT_EQ(last_heartbeat().error_bits & proto::error_bit::kEmergencyStop, proto::error_bit::kEmergencyStop);
  EXPECT_EQ(node_.on_system_frame(arm_frame(proto::ArmAction::kClearFaults), now_us_), FrameOutcome::kAccepted);
  for (int i = 0; i < 100; ++i) tick();
  EXPECT_EQ(last_heartbeat().state, proto::JointState::kIdle);
  EXPECT_EQ(last_heartbeat().error_bits, 0u);
}

TEST_F(JointNodeTest, CommandTimeoutWithoutOperatorFrames) {
  tick();
  node_.on_system_frame(arm_frame(proto::ArmAction::kArm), now_us_);
  for (int i = 0; i < 400; ++i) {
    if (i % 100 == 0) node_.on_system_frame(frame_of(proto::OperatorHeartbeat{}), now_us_);
    tick();
  }
  EXPECT_TRUE(controller_.state_machine().armed());
  for (int i = 0; i < 700; ++i) tick();  // 0.5 s default timeout
  EXPECT_EQ(last_heartbeat().state, proto::JointState::kFault);
  EXPECT_NE(last_heartbeat().error_bits & proto::error_bit::kCommandTimeout, 0u);
}

TEST_F(JointNodeTest, VersionReply) {
  tick();
  sent_.clear();
  EXPECT_EQ(node_.on_system_frame(frame_of(proto::VersionRequest{}), now_us_), FrameOutcome::kAccepted);
  drain();
  const auto r = sent_of(proto::MessageKind::kVersionReply);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].version_reply.protocol_major, proto::kProtocolVersionMajor);
  EXPECT_EQ(r[0].version_reply.protocol_minor, proto::kProtocolVersionMinor);
  EXPECT_EQ(r[0].version_reply.firmware_minor, settings_.firmware_minor);
  EXPECT_EQ(r[0].version_reply.param_schema, proto::kParamSchemaVersion);
}

TEST_F(JointNodeTest, ParamGetReturnsConfiguredValues) {
  tick();
  auto r = param(proto::ParamOp::kGet, param_id::kCommandTimeoutS);
  EXPECT_EQ(r.status, proto::ParamStatus::kOk);
  EXPECT_FLOAT_EQ(r.value, config_.supervisor.command_timeout_s);
  r = param(proto::ParamOp::kGet, param_id::kNodeId);
  EXPECT_FLOAT_EQ(r.value, kNode);
  r = param(proto::ParamOp::kGet, param_id::kFirmwareBuild);
  EXPECT_FLOAT_EQ(r.value, 1234.0f);
  r = param(proto::ParamOp::kGet, param_id::kPidKp);
  EXPECT_FLOAT_EQ(r.value, config_.pid.kp_per_kPa);
  r = param(proto::ParamOp::kGet, 999);
  EXPECT_EQ(r.status, proto::ParamStatus::kUnknownId);
  // Every parameter of the table can be read.
  for (std::size_t i = 0; i < parameter_count(); ++i) {
    EXPECT_TRUE(node_.get_param(parameters()[i].bus_id, nullptr)) << parameters()[i].name;
  }
}

TEST_F(JointNodeTest, ParamSetWhileDisarmedReachesTheController) {
  tick();
  auto r = param(proto::ParamOp::kSet, param_id::kCommandTimeoutS, 1.25f);
  EXPECT_EQ(r.status, proto::ParamStatus::kOk);
  EXPECT_FLOAT_EQ(r.value, 1.25f);
  EXPECT_FLOAT_EQ(controller_.config().supervisor.command_timeout_s, 1.25f);
  r = param(proto::ParamOp::kSet, param_id::kPressureMaxKPa, 120.0f);
  EXPECT_EQ(r.status, proto::ParamStatus::kOk);
  EXPECT_DOUBLE_EQ(controller_.config().mpc_limits.pressure_max_kPa, 120.0);
  r = param(proto::ParamOp::kSet, param_id::kStiffnessSlope, -30.0f);
  EXPECT_EQ(r.status, proto::ParamStatus::kOk);
  EXPECT_FALSE(controller_.config().explicit_stiffness_slope);
  r = param(proto::ParamOp::kSet, param_id::kExplicitSlope, 1.0f);
  EXPECT_EQ(r.status, proto::ParamStatus::kOk);
  EXPECT_TRUE(controller_.config().explicit_stiffness_slope);
  EXPECT_DOUBLE_EQ(controller_.config().stiffness_slope_kPa_per_rad, -30.0);
  r = param(proto::ParamOp::kSet, param_id::kMpcWeightQ, 2000.0f);
  EXPECT_EQ(r.status, proto::ParamStatus::kOk);
  EXPECT_DOUBLE_EQ(controller_.config().mpc_weights.angle_per_rad2, 2000.0);
}

// One map: every parameter of the table that fills a ControllerConfig field reads that field over the bus, and a
// set of it (disarmed, to a value in range that configure() accepts) changes that field and no other.
TEST_F(JointNodeTest, EveryTableParameterGetsAndSetsItsField) {
  tick();
  int sets_accepted = 0;
  for (std::size_t i = 0; i < parameter_count(); ++i) {
    const ParameterDef& p = parameters()[i];
    if (!p.fills_config()) continue;
    float value = 0.0f;
    ASSERT_TRUE(node_.get_param(p.bus_id, &value)) << p.name;
    EXPECT_EQ(value, static_cast<float>(p.get(controller_.config()))) << p.name;
    const ControllerConfig before = controller_.config();
    // A nearby value in range: the default nudged by 1 % (or to 1 from 0 for a flag), clamped.
    double v = p.type == ParamType::kFloat32 ? p.get(before) * 1.01 + (p.max - p.min) * 1e-6 : p.get(before) + 1.0;
    if (v > p.max) v = p.type == ParamType::kFloat32 ? p.get(before) * 0.99 - (p.max - p.min) * 1e-6 : p.get(before) - 1.0;
    if (v < p.min || v > p.max) continue;
    const float sent = static_cast<float>(v);
    if (node_.set_param(p.bus_id, sent) != proto::ParamStatus::kOk) {
      // Refused by configure(): nothing changed.
      for (std::size_t j = 0; j < parameter_count(); ++j) {
        const ParameterDef& q = parameters()[j];
        if (q.fills_config()) {
          EXPECT_EQ(q.get(controller_.config()), q.get(before)) << p.name << " moved " << q.name;
        }
      }
      continue;
    }
    ++sets_accepted;
    EXPECT_EQ(p.get(controller_.config()), static_cast<double>(sent)) << p.name;
    ASSERT_TRUE(node_.get_param(p.bus_id, &value));
    EXPECT_EQ(value, sent) << p.name;
    ASSERT_EQ(controller_.configure(before), ConfigError::kOk) << p.name;  // back for the next one
  }
  EXPECT_GT(sets_accepted, 60);
}

// The node keeps no copy: a configuration given to the controller directly is what the bus reads.
TEST_F(JointNodeTest, ParamGetReadsTheControllersConfiguration) {
  tick();
  ControllerConfig c = controller_.config();
  c.pid.ki_per_kPa_s = 0.75f;
  ASSERT_EQ(controller_.configure(c), ConfigError::kOk);
  float value = 0.0f;
  ASSERT_TRUE(node_.get_param(31, &value));
  EXPECT_EQ(value, 0.75f);
}

TEST_F(JointNodeTest, ParamSetWhileArmedIsRefusedAndChangesNothing) {
  tick();
  node_.on_system_frame(arm_frame(proto::ArmAction::kArm), now_us_);
  tick();
  ASSERT_TRUE(controller_.state_machine().armed());
  const auto r = param(proto::ParamOp::kSet, param_id::kCommandTimeoutS, 1.25f);
  EXPECT_EQ(r.status, proto::ParamStatus::kBusyArmed);
  EXPECT_FLOAT_EQ(r.value, config_.supervisor.command_timeout_s);
  EXPECT_FLOAT_EQ(controller_.config().supervisor.command_timeout_s, config_.supervisor.command_timeout_s);
  EXPECT_EQ(param(proto::ParamOp::kSet, param_id::kTelemetryRateHz, 10.0f).status,
            proto::ParamStatus::kBusyArmed);
  EXPECT_EQ(node_.counters().param_refused, 2u);
}

TEST_F(JointNodeTest, ParamSetCannotRaiseCompiledLimits) {
  tick();
  EXPECT_EQ(param(proto::ParamOp::kSet, param_id::kPressureMaxKPa, 200.0f).status,
            proto::ParamStatus::kOutOfRange);
  EXPECT_EQ(param(proto::ParamOp::kSet, param_id::kThetaMaxRad, 1.6f).status,
            proto::ParamStatus::kOutOfRange);
  EXPECT_EQ(param(proto::ParamOp::kSet, param_id::kFirmwareBuild, 1.0f).status,
            proto::ParamStatus::kReadOnly);
  EXPECT_EQ(param(proto::ParamOp::kSet, param_id::kTelemetryRateHz, 10.5f).status,
            proto::ParamStatus::kNotInteger);
  EXPECT_EQ(param(proto::ParamOp::kSet, 999, 1.0f).status, proto::ParamStatus::kUnknownId);
  EXPECT_DOUBLE_EQ(controller_.config().mpc_limits.pressure_max_kPa, config_.mpc_limits.pressure_max_kPa);
}

TEST_F(JointNodeTest, ParamSetRefusedByConfigureKeepsTheOldConfig) {
  tick();
  // Inside the table's range, but theta_min above theta_max is an invalid MPC configuration.
  ASSERT_EQ(param(proto::ParamOp::kSet, param_id::kThetaMaxRad, 0.0f).status, proto::ParamStatus::kOk);
  const auto r = param(proto::ParamOp::kSet, param_id::kThetaMinRad, 0.0f);
  if (r.status == proto::ParamStatus::kOk) {
    // Equal limits are valid for the MPC; then the config must carry them.
    EXPECT_DOUBLE_EQ(controller_.config().mpc_limits.theta_min_rad, 0.0);
  } else {
    EXPECT_EQ(r.status, proto::ParamStatus::kOutOfRange);
    EXPECT_NE(node_.counters().last_config_error, ConfigError::kOk);
    EXPECT_DOUBLE_EQ(controller_.config().mpc_limits.theta_min_rad, config_.mpc_limits.theta_min_rad);
  }
  // All MPC weights zero is refused by the MPC: the last one can't be set to 0.
  ASSERT_EQ(param(proto::ParamOp::kSet, param_id::kMpcWeightQ, 0.0f).status, proto::ParamStatus::kOk);
  ASSERT_EQ(param(proto::ParamOp::kSet, param_id::kMpcWeightR, 0.0f).status, proto::ParamStatus::kOk);
  const auto s = param(proto::ParamOp::kSet, param_id::kMpcWeightS, 0.0f);
  EXPECT_EQ(s.status, proto::ParamStatus::kOutOfRange);
  EXPECT_EQ(node_.counters().last_config_error, ConfigError::kMpc);
  EXPECT_GT(controller_.config().mpc_weights.pressure_per_kPa2, 0.0);
}

// Defect 6 of issue 13: a pressure_min_kPa above 0 was refused ("stiffness target parameters invalid") although
// the table allows 0-50: the minimum was not carried into the stiffness limits as the maximum was.
TEST_F(JointNodeTest, PressureMinimumIsCarriedIntoTheStiffnessLimits) {
  tick();
  const auto r = param(proto::ParamOp::kSet, param_id::kPressureMinKPa, 20.0f);
  EXPECT_EQ(r.status, proto::ParamStatus::kOk);
  EXPECT_FLOAT_EQ(r.value, 20.0f);
  EXPECT_DOUBLE_EQ(controller_.config().mpc_limits.pressure_min_kPa, 20.0);
  EXPECT_DOUBLE_EQ(controller_.config().stiffness_limits.pressure_min_kPa, 20.0);
  EXPECT_DOUBLE_EQ(controller_.config().stiffness_limits.stiffness_pressure_min_kPa, 20.0);
  // A stiffness pressure below the new minimum is refused, one above it accepted.
  proto::Setpoint sp;
  sp.theta_goal_rad = 0.1f;
  sp.stiffness_pressure_kPa = 10.0f;
  EXPECT_EQ(node_.on_system_frame(frame_of(sp), now_us_), FrameOutcome::kRefused);
  sp.stiffness_pressure_kPa = 30.0f;
  EXPECT_EQ(node_.on_system_frame(frame_of(sp), now_us_), FrameOutcome::kAccepted);
}

// Lowering and raising pressure_max_kPa again gives the boot's stiffness range back (the P_S range is the boot
// range cut to the bladder limits, not a ratchet).
TEST_F(JointNodeTest, StiffnessRangeFollowsThePressureLimitsBothWays) {
  tick();
  ASSERT_EQ(param(proto::ParamOp::kSet, param_id::kPressureMaxKPa, 66.0f).status, proto::ParamStatus::kOk);
  EXPECT_DOUBLE_EQ(controller_.config().stiffness_limits.stiffness_pressure_max_kPa, 66.0);
  ASSERT_EQ(param(proto::ParamOp::kSet, param_id::kPressureMaxKPa, 137.9f).status, proto::ParamStatus::kOk);
  // The parameter travels as float: 137.9f is a little below the boot's 137.9, and the range is cut to it.
  EXPECT_DOUBLE_EQ(controller_.config().stiffness_limits.stiffness_pressure_max_kPa, static_cast<double>(137.9f));
  ASSERT_EQ(param(proto::ParamOp::kSet, param_id::kPressureMinKPa, 30.0f).status, proto::ParamStatus::kOk);
  ASSERT_EQ(param(proto::ParamOp::kSet, param_id::kPressureMinKPa, 0.0f).status, proto::ParamStatus::kOk);
  EXPECT_DOUBLE_EQ(controller_.config().stiffness_limits.stiffness_pressure_min_kPa,
                   config_.stiffness_limits.stiffness_pressure_min_kPa);
}

// Found by the soak: a telemetry rate set restarted the heartbeat's schedule too (an extra, early heartbeat).
TEST_F(JointNodeTest, ATelemetryRateSetKeepsTheHeartbeatPeriod) {
  for (int i = 0; i < 150; ++i) tick();  // heartbeats at 1 ms and 101 ms
  ASSERT_EQ(param(proto::ParamOp::kSet, param_id::kTelemetryRateHz, 50.0f).status, proto::ParamStatus::kOk);
  sent_.clear();
  sent_at_us_.clear();
  for (int i = 0; i < 300; ++i) tick();
  std::vector<uint64_t> times;
  for (std::size_t i = 0; i < sent_.size(); ++i) {
    if (sent_[i].kind == proto::MessageKind::kHeartbeat) times.push_back(sent_at_us_[i]);
  }
  EXPECT_EQ(times, (std::vector<uint64_t>{201000u, 301000u, 401000u}));
  const auto state = sent_of(proto::MessageKind::kTelemetryState);
  EXPECT_EQ(state.size(), 15u);  // at once, then every 20 ms
}

TEST_F(JointNodeTest, TelemetryAtTheConfiguredRate) {
  tick();
  ASSERT_EQ(param(proto::ParamOp::kSet, param_id::kTelemetryRateHz, 50.0f).status, proto::ParamStatus::kOk);
  sent_.clear();
  for (int i = 0; i < 1000; ++i) tick();
  const auto state = sent_of(proto::MessageKind::kTelemetryState);
  const auto control = sent_of(proto::MessageKind::kTelemetryControl);
  EXPECT_EQ(state.size(), 50u);
  EXPECT_EQ(control.size(), 50u);
  EXPECT_NEAR(state.back().telemetry_state.pressure_0_kPa, controller_.status().pressure_kPa[0], 0.02f);
  EXPECT_EQ(control.back().telemetry_control.mpc_status, proto::MpcStatus::kNotRun);
  ASSERT_EQ(param(proto::ParamOp::kSet, param_id::kTelemetryRateHz, 0.0f).status, proto::ParamStatus::kOk);
  sent_.clear();
  for (int i = 0; i < 100; ++i) tick();
  EXPECT_TRUE(sent_of(proto::MessageKind::kTelemetryState).empty());
}

TEST_F(JointNodeTest, EmergencyStopActsOnItsIdAloneWhateverThePayload) {
  proto::CanFrame empty{};
  empty.id = proto::make_id(kNode, proto::EmergencyStop::kCommand);
  empty.dlc = 0;  // `cansend vcan0 0E2#`
  proto::CanFrame garbage = empty;
  garbage.dlc = 3;
  garbage.data[0] = 0xAB;
  proto::CanFrame other_node = empty;
  other_node.id = proto::make_id(kNode + 1, proto::EmergencyStop::kCommand);
  for (const proto::CanFrame& stop : {empty, garbage, frame_of(proto::EmergencyStop{})}) {
    tick();
    ASSERT_EQ(node_.on_system_frame(arm_frame(proto::ArmAction::kClearFaults), now_us_), FrameOutcome::kAccepted);
    tick();
    ASSERT_EQ(node_.on_system_frame(arm_frame(proto::ArmAction::kArm), now_us_), FrameOutcome::kAccepted);
    proto::SetMode mode;
    mode.mode = proto::ControlMode::kHoldPressures;
    ASSERT_EQ(node_.on_system_frame(frame_of(mode), now_us_), FrameOutcome::kAccepted);
    tick();
    ASSERT_EQ(controller_.status().state, JointState::kClosedLoop);
    EXPECT_NE(node_.on_system_frame(other_node, now_us_), FrameOutcome::kAccepted);  // not our stop
    tick();
    ASSERT_EQ(controller_.status().state, JointState::kClosedLoop);
    const proto::CommandAck a = ack_of(stop);
    EXPECT_TRUE(a.accepted);
    EXPECT_EQ(a.command, proto::EmergencyStop::kCommand);
    const TickOutputs out = tick();
    EXPECT_EQ(controller_.status().state, JointState::kFault);
    EXPECT_EQ(controller_.status().latched_faults & kFaultEmergencyStop, kFaultEmergencyStop);
    EXPECT_FLOAT_EQ(out.valve_command[0], -1.0f);
    EXPECT_FLOAT_EQ(out.valve_command[1], -1.0f);
  }
  EXPECT_EQ(node_.counters().odd_emergency_stops, 2u);  // the empty and the garbage one, not the plain one
}

TEST_F(JointNodeTest, EveryCommandIsAcknowledgedWithItsReason) {
  tick();
  proto::SetMode mpc;
  mpc.mode = proto::ControlMode::kMpc;
  proto::CommandAck a = ack_of(frame_of(mpc));  // not armed
  EXPECT_FALSE(a.accepted);
  EXPECT_EQ(a.command, proto::SetMode::kCommand);
  EXPECT_EQ(a.detail, static_cast<uint8_t>(proto::ControlMode::kMpc));
  EXPECT_EQ(a.reason, proto::AckReason::kNotArmed);
  a = ack_of(arm_frame(proto::ArmAction::kArm));
  EXPECT_TRUE(a.accepted);
  EXPECT_EQ(a.reason, proto::AckReason::kAccepted);
  EXPECT_EQ(a.detail, static_cast<uint8_t>(proto::ArmAction::kArm));
  tick();
  EXPECT_TRUE(ack_of(frame_of(mpc)).accepted);
  proto::Setpoint sp;
  sp.theta_goal_rad = 1.35f;  // inside the signal, beyond theta_max_rad 1.3
  sp.stiffness_pressure_kPa = 40.0f;
  EXPECT_EQ(ack_of(frame_of(sp)).reason, proto::AckReason::kOutOfRange);
  proto::CanFrame beyond_signal = frame_of(sp);  // 4.0 rad: the codec refuses it
  const int32_t raw = 40000;
  std::memcpy(beyond_signal.data, &raw, 4);
  a = ack_of(beyond_signal);
  EXPECT_EQ(a.command, proto::Setpoint::kCommand);
  EXPECT_EQ(a.reason, proto::AckReason::kOutOfRange);
  proto::CanFrame short_setpoint = frame_of(sp);
  short_setpoint.dlc = 4;
  EXPECT_EQ(ack_of(short_setpoint).reason, proto::AckReason::kMalformed);
  proto::SetpointStiffness sps;  // found by the soak: a malformed setpoint_stiffness went unanswered
  sps.theta_goal_rad = 0.1f;
  sps.stiffness_Nm_per_rad = 3.0f;
  proto::CanFrame short_stiffness = frame_of(sps);
  short_stiffness.dlc = 5;
  a = ack_of(short_stiffness);
  EXPECT_EQ(a.command, proto::SetpointStiffness::kCommand);
  EXPECT_EQ(a.reason, proto::AckReason::kMalformed);
  proto::CanFrame bad_mode = frame_of(mpc);
  bad_mode.data[0] = 9;
  EXPECT_EQ(ack_of(bad_mode).reason, proto::AckReason::kInvalidMode);
  proto::DirectPressure dp;
  dp.pressure_d0_kPa = 200.0f;  // above P_max
  EXPECT_EQ(ack_of(frame_of(dp)).reason, proto::AckReason::kOutOfRange);
  EXPECT_EQ(ack_of(param_frame(proto::ParamOp::kSet, param_id::kPidKp, 50.0f)).reason,
            proto::AckReason::kArmed);
  EXPECT_EQ(ack_of(param_frame(proto::ParamOp::kGet, 999, 0.0f)).reason, proto::AckReason::kUnknownParam);
  EXPECT_TRUE(ack_of(param_frame(proto::ParamOp::kGet, param_id::kPidKp, 0.0f)).accepted);
  EXPECT_TRUE(ack_of(frame_of(proto::EmergencyStop{})).accepted);
  tick();
  EXPECT_EQ(ack_of(arm_frame(proto::ArmAction::kArm)).reason, proto::AckReason::kFaultLatched);
  EXPECT_TRUE(ack_of(arm_frame(proto::ArmAction::kClearFaults)).accepted);
  // Neither the operator heartbeat nor another node's command is acknowledged; the ack counter counts on.
  sent_.clear();
  node_.on_system_frame(frame_of(proto::OperatorHeartbeat{}), now_us_);
  node_.on_system_frame(frame_of(proto::ArmRequest{proto::ArmAction::kArm}, kNode + 1), now_us_);
  drain();
  EXPECT_TRUE(acks().empty());
  const proto::CommandAck first = ack_of(arm_frame(proto::ArmAction::kDisarm));
  const proto::CommandAck second = ack_of(arm_frame(proto::ArmAction::kDisarm));
  EXPECT_EQ(static_cast<uint8_t>(second.counter - first.counter), 1);
  EXPECT_EQ(node_.counters().acks_sent, 17u);
}

TEST_F(JointNodeTest, EveryParamRequestGetsAResponseEvenNanInfBadOpOrShort) {
  tick();
  auto send_raw = [&](proto::CanFrame f) {
    sent_.clear();
    EXPECT_NE(node_.on_system_frame(f, now_us_), FrameOutcome::kAccepted);
    drain();
    const auto r = sent_of(proto::MessageKind::kParamResponse);
    EXPECT_EQ(r.size(), 1u);
    EXPECT_EQ(acks().size(), 1u);
    return r.empty() ? proto::ParamResponse{} : r.back().param_response;
  };
  const uint16_t id = param_id::kCommandTimeoutS;
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                    -std::numeric_limits<float>::infinity(), 2e9f}) {
    proto::CanFrame f = param_frame(proto::ParamOp::kSet, id, 1.0f);
    std::memcpy(&f.data[4], &bad, 4);
    const proto::ParamResponse r = send_raw(f);
    EXPECT_EQ(r.status, proto::ParamStatus::kOutOfRange) << bad;
    EXPECT_EQ(r.param_id, id);
    EXPECT_EQ(r.op, proto::ParamOp::kSet);
    EXPECT_FLOAT_EQ(r.value, config_.supervisor.command_timeout_s);  // unchanged, and said so
    EXPECT_EQ(acks().back().reason, proto::AckReason::kOutOfRange);
  }
  proto::CanFrame bad_op = param_frame(proto::ParamOp::kSet, id, 1.0f);
  bad_op.data[0] = 7;
  proto::ParamResponse r = send_raw(bad_op);
  EXPECT_EQ(r.status, proto::ParamStatus::kBadOp);
  EXPECT_EQ(r.param_id, id);
  EXPECT_EQ(acks().back().reason, proto::AckReason::kBadOp);
  EXPECT_EQ(acks().back().detail, 7);
  proto::CanFrame short_request = param_frame(proto::ParamOp::kGet, id, 0.0f);
  short_request.dlc = 3;
  r = send_raw(short_request);
  EXPECT_EQ(r.status, proto::ParamStatus::kMalformed);
  EXPECT_EQ(r.param_id, id);
  EXPECT_EQ(acks().back().reason, proto::AckReason::kMalformed);
  EXPECT_FLOAT_EQ(controller_.config().supervisor.command_timeout_s, config_.supervisor.command_timeout_s);
}

TEST_F(JointNodeTest, NodeIdRenumbersTheSystemBusOnly) {
  tick();
  ASSERT_EQ(param(proto::ParamOp::kSet, param_id::kNodeId, 9.0f).status, proto::ParamStatus::kOk);
  // The plant I/O bus is wiring: the sensors keep coming under the old id and are still taken.
  sent_.clear();
  for (int i = 0; i < 200; ++i) tick();  // tick() sends node kNode's sensor frames and checks they are accepted
  const auto hb = sent_of(proto::MessageKind::kHeartbeat);
  ASSERT_FALSE(hb.empty());
  for (const auto& m : hb) EXPECT_EQ(m.node, 9);
  proto::CanFrame valves;
  ASSERT_TRUE(node_.valve_command_frame(TickOutputs{}, &valves));
  EXPECT_EQ(proto::node_of(valves.id), kNode);
  proto::PressureSample p;
  EXPECT_EQ(node_.on_plant_frame(frame_of(p, 9)), FrameOutcome::kIgnored);
  // The joint can still be armed (its sensors are fresh) under its new id.
  EXPECT_TRUE(ack_of(frame_of(proto::ArmRequest{proto::ArmAction::kArm}, 9)).accepted);
  EXPECT_EQ(sent_of(proto::MessageKind::kCommandAck).back().node, 9);
}

TEST_F(JointNodeTest, SolveTimeIsZeroInATelemetryPeriodWithoutASolve) {
  ASSERT_EQ(param(proto::ParamOp::kSet, param_id::kTelemetryRateHz, 100.0f).status, proto::ParamStatus::kOk);
  auto run = [&](int ticks) {
    for (int i = 0; i < ticks; ++i) {
      tick();
      node_.report_loop_timing(0.0004f, false);
    }
  };
  tick();
  node_.on_system_frame(arm_frame(proto::ArmAction::kArm), now_us_);
  proto::SetMode mode;
  mode.mode = proto::ControlMode::kMpc;
  node_.on_system_frame(frame_of(mode), now_us_);
  run(100);
  auto control = sent_of(proto::MessageKind::kTelemetryControl);
  ASSERT_FALSE(control.empty());
  EXPECT_NEAR(control.back().telemetry_control.solve_time_s, 0.0004f, 1e-6f);
  mode.mode = proto::ControlMode::kHoldPressures;  // no MPC from here on
  node_.on_system_frame(frame_of(mode), now_us_);
  run(30);
  sent_.clear();
  run(100);
  control = sent_of(proto::MessageKind::kTelemetryControl);
  ASSERT_EQ(control.size(), 10u);
  for (const auto& m : control) {
    EXPECT_EQ(m.telemetry_control.solve_time_s, 0.0f);
    EXPECT_EQ(m.telemetry_control.mpc_status, proto::MpcStatus::kNotRun);
  }
}

TEST_F(JointNodeTest, NodeIdParameterMovesTheNode) {
  tick();
  const auto r = param(proto::ParamOp::kSet, param_id::kNodeId, 9.0f);
  EXPECT_EQ(r.status, proto::ParamStatus::kOk);
  EXPECT_EQ(node_.settings().node_id, 9);
  EXPECT_EQ(node_.on_system_frame(arm_frame(proto::ArmAction::kArm), now_us_), FrameOutcome::kIgnored);
  EXPECT_EQ(node_.on_system_frame(frame_of(proto::ArmRequest{proto::ArmAction::kArm}, 9), now_us_),
            FrameOutcome::kAccepted);
}

TEST_F(JointNodeTest, PlantFramesBecomeTickInputs) {
  proto::PressureSample p;
  p.pressure_0_kPa = 12.345f;
  p.pressure_1_kPa = 67.891f;
  proto::ImuAccel a;
  a.accel_x_m_per_s2 = -1.5f;
  a.accel_y_m_per_s2 = 9.5f;
  proto::ImuGyro g;
  g.gyro_z_rad_per_s = 0.125f;
  node_.on_plant_frame(frame_of(p));
  node_.on_plant_frame(frame_of(a));
  TickInputs in = node_.take_tick_inputs(5000);
  EXPECT_EQ(in.now_us, 5000u);
  EXPECT_TRUE(in.pressure_fresh);
  EXPECT_EQ(in.pressure_kPa[0], 12.345f);  // float32 on the wire: exact
  EXPECT_EQ(in.pressure_kPa[1], 67.891f);
  EXPECT_FALSE(in.imu_fresh);  // the gyro half is missing
  node_.on_plant_frame(frame_of(g));
  in = node_.take_tick_inputs(6000);
  EXPECT_FALSE(in.pressure_fresh);
  EXPECT_EQ(in.pressure_kPa[0], 12.345f);  // held
  EXPECT_TRUE(in.imu_fresh);
  EXPECT_EQ(in.imu.accel_x_m_per_s2, -1.5f);
  EXPECT_EQ(in.imu.accel_y_m_per_s2, 9.5f);
  EXPECT_EQ(in.imu.gyro_z_rad_per_s, 0.125f);
  EXPECT_FALSE(node_.take_tick_inputs(7000).imu_fresh);
  // Another node's samples are not ours.
  EXPECT_EQ(node_.on_plant_frame(frame_of(p, 8)), FrameOutcome::kIgnored);
}

// The plant's streams are decoded each into its own message (on_plant_frame): what they refuse is classified
// as the generic decoder says, and every other frame on the plant bus still takes the generic path.
TEST_F(JointNodeTest, BadPlantFramesAreClassifiedLikeTheGenericDecoderSaysAndChangeNothing) {
  proto::PressureSample p;
  p.pressure_0_kPa = 12.0f;
  proto::CanFrame short_sample = frame_of(p);
  short_sample.dlc = 7;
  EXPECT_EQ(node_.on_plant_frame(short_sample), FrameOutcome::kMalformed);
  EXPECT_EQ(node_.counters().last_decode_status, proto::DecodeStatus::kWrongDlc);
  proto::ImuGyro g;
  proto::CanFrame nan_gyro = frame_of(g);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&nan_gyro.data[0], &nan, 4);
  EXPECT_EQ(node_.on_plant_frame(nan_gyro), FrameOutcome::kMalformed);
  EXPECT_EQ(node_.counters().last_decode_status, proto::DecodeStatus::kNotANumber);
  proto::ImuAccel a;
  EXPECT_EQ(node_.on_plant_frame(frame_of(a, 8)), FrameOutcome::kIgnored);  // another node's
  EXPECT_EQ(node_.counters().last_decode_status, proto::DecodeStatus::kWrongNode);
  proto::CanFrame reserved = frame_of(proto::LockstepTick{});
  reserved.id = 0x7FF;
  EXPECT_EQ(node_.on_plant_frame(reserved), FrameOutcome::kMalformed);
  EXPECT_EQ(node_.counters().last_decode_status, proto::DecodeStatus::kReservedId);
  proto::CanFrame unknown{};
  unknown.id = proto::make_id(kNode, 0x1F);
  unknown.dlc = 8;
  EXPECT_EQ(node_.on_plant_frame(unknown), FrameOutcome::kUnknown);
  EXPECT_EQ(node_.on_plant_frame(frame_of(proto::ValveCommand{})), FrameOutcome::kIgnored);  // our own output
  EXPECT_EQ(node_.on_plant_frame(frame_of(proto::Heartbeat{})), FrameOutcome::kWrongBus);
  for (const proto::CanFrame& f : {short_sample, nan_gyro, reserved, unknown}) {
    // The verdict kept is the generic decoder's for the same frame.
    node_.on_plant_frame(f);
    proto::Message m;
    EXPECT_EQ(node_.counters().last_decode_status, proto::decode(f, kNode, &m));
  }
  const TickInputs in = node_.take_tick_inputs(1000);
  EXPECT_FALSE(in.pressure_fresh);
  EXPECT_FALSE(in.imu_fresh);
  uint32_t seq = 0, t = 0;
  EXPECT_FALSE(node_.take_lockstep_tick(&seq, &t));
  EXPECT_EQ(node_.counters().malformed_frames, 3u + 3u);
  EXPECT_EQ(node_.counters().unknown_frames, 2u);
  EXPECT_EQ(node_.counters().ignored_frames, 2u);
  EXPECT_EQ(node_.counters().wrong_bus_frames, 1u);
}

TEST_F(JointNodeTest, HeartbeatsAndTelemetryPairsSentAreCounted) {
  settings_.telemetry_rate_hz = 100;
  ASSERT_EQ(node_.boot(config_, settings_), ConfigError::kOk);
  for (int i = 0; i < 250; ++i) tick();
  EXPECT_EQ(sent_of(proto::MessageKind::kHeartbeat).size(), 3u);  // at 1, 101 and 201 ms
  EXPECT_EQ(node_.counters().heartbeats_sent, 3u);
  EXPECT_EQ(sent_of(proto::MessageKind::kTelemetryControl).size(), 25u);
  EXPECT_EQ(node_.counters().telemetry_sent, 25u);
}

TEST_F(JointNodeTest, LockstepTickAndValveCommandFrame) {
  uint32_t seq = 0, t = 0;
  EXPECT_FALSE(node_.take_lockstep_tick(&seq, &t));
  proto::LockstepTick lt;
  lt.sequence = 41;
  lt.time_us = 42000;
  EXPECT_EQ(node_.on_plant_frame(frame_of(lt)), FrameOutcome::kAccepted);
  ASSERT_TRUE(node_.take_lockstep_tick(&seq, &t));
  EXPECT_EQ(seq, 41u);
  EXPECT_EQ(t, 42000u);
  EXPECT_FALSE(node_.take_lockstep_tick(&seq, &t));

  TickOutputs out;
  out.valve_command[0] = 0.123456789f;
  out.valve_command[1] = -0.75f;
  proto::CanFrame f;
  ASSERT_TRUE(node_.valve_command_frame(out, &f));
  proto::ValveCommand v;
  ASSERT_EQ(proto::decode(f, kNode, &v), proto::DecodeStatus::kOk);
  EXPECT_EQ(v.valve_0, out.valve_command[0]);
  EXPECT_EQ(v.valve_1, out.valve_command[1]);
  out.valve_command[0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(node_.valve_command_frame(out, &f));
}

TEST_F(JointNodeTest, FullTransmitRingDropsNewFramesAndCountsThem) {
  for (std::size_t i = 0; i < JointNode::kTxCapacity + 5; ++i) {
    node_.on_system_frame(frame_of(proto::VersionRequest{}), 0);
  }
  EXPECT_EQ(node_.tx_pending(), JointNode::kTxCapacity);
  EXPECT_EQ(node_.counters().tx_overflows, 5u);
  proto::CanFrame f;
  std::size_t n = 0;
  while (node_.pop_tx(&f)) ++n;
  EXPECT_EQ(n, JointNode::kTxCapacity);
  EXPECT_FALSE(node_.pop_tx(nullptr));
}

TEST(JointNodeBoot, InvalidSettingsOrConfigFailTheBoot) {
  JointController controller;
  JointNode node(&controller);
  JointNodeSettings bad;
  bad.node_id = 0;
  EXPECT_EQ(validate(bad), JointNodeSettingsStatus::kBadNodeId);
  EXPECT_EQ(node.boot(ControllerConfig{}, bad), ConfigError::kLimits);
  EXPECT_EQ(controller.status().state, JointState::kFault);  // the status is assembled when asked for
  node.tick(TickInputs{});
  EXPECT_EQ(controller.status().state, JointState::kFault);

  JointNodeSettings rate;
  rate.telemetry_rate_hz = 2000;
  EXPECT_EQ(validate(rate), JointNodeSettingsStatus::kBadTelemetryRate);
  JointNodeSettings hb;
  hb.heartbeat_period_us = 0;
  EXPECT_EQ(validate(hb), JointNodeSettingsStatus::kBadHeartbeatPeriod);
  JointNodeSettings cause;
  cause.reset_cause = static_cast<proto::ResetCause>(proto::kResetCauseCount);
  EXPECT_EQ(validate(cause), JointNodeSettingsStatus::kBadResetCause);
  EXPECT_STRNE(to_string(JointNodeSettingsStatus::kBadResetCause), "unknown");

  JointController c2;
  JointNode n2(&c2);
  ControllerConfig cfg;
  cfg.inner_period_s = 0.5f;
  EXPECT_EQ(n2.boot(cfg, JointNodeSettings{}), ConfigError::kTiming);
}

TEST(JointNodeStrings, EveryValueHasAName) {
  EXPECT_STREQ(to_string(FrameOutcome::kMalformed), "malformed");
  EXPECT_STREQ(to_string(FrameOutcome::kWrongBus), "wrong bus");
  EXPECT_STREQ(to_string(JointNodeSettingsStatus::kOk), "ok");
  EXPECT_STREQ(to_string(static_cast<FrameOutcome>(99)), "unknown");
}

}  // namespace
}  // namespace softjoint::joint
