// JointApp on a fake BoardPort: the inner tick's order (frames, sensors, controller, outputs), lockstep timing,
// the MPC hand-off between contexts, overruns in the heartbeat, parameter frames held while the MPC is busy,
// parameter storage.
#include "softjoint_fw/app/joint_app.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <memory>
#include <utility>
#include <vector>

#include "softjoint/joint/parameter_table.hpp"
#include "softjoint/protocol/messages.hpp"

namespace softjoint::fw::app {
namespace {

namespace proto = protocol;
constexpr uint16_t kTelemetryRateId = 2;  // the parameter table's telemetry_rate_hz
constexpr uint8_t kNode = 1;

class FakePort final : public BoardPort {
 public:
  uint64_t now_us() override { return now; }
  void read_sensors(SensorReadings* r) override { *r = sensors; }
  void write_valves(const float command[2]) override {
    valve[0] = command[0];
    valve[1] = command[1];
    ++valve_writes;
  }
  bool receive_system_frame(proto::CanFrame* f) override { return pop(&system_in, f); }
  bool send_system_frame(const proto::CanFrame& f) override {
    system_out.push_back(f);
    return true;
  }
  bool receive_plant_frame(proto::CanFrame* f) override { return pop(&plant_in, f); }
  bool send_plant_frame(const proto::CanFrame& f) override {
    plant_out.push_back(f);
    return true;
  }
  void request_mpc() override { ++mpc_requests; }
  void kick_watchdog() override { ++kicks; }
  StoredRecord load_parameters(ParameterRecord* r) override {
    if (refuse_stored) return StoredRecord::kRefused;
    if (!has_stored) return StoredRecord::kNone;
    *r = stored;
    return StoredRecord::kLoaded;
  }
  bool store_parameters(const ParameterRecord& r) override {
    stored = r;
    has_stored = true;
    ++stores;
    return true;
  }
  void system_frame_handled(const proto::CanFrame& f, joint::FrameOutcome outcome, uint64_t) override {
    handled.emplace_back(f, outcome);
  }
  uint32_t work_counter() override { return counter += counter_step; }  // every read counter_step counts later
  uint32_t work_per_count() override { return 4; }
  uint32_t work_per_second() override { return 1000000; }

  static bool pop(std::deque<proto::CanFrame>* q, proto::CanFrame* f) {
    if (q->empty()) return false;
    *f = q->front();
    q->pop_front();
    return true;
  }

  uint64_t now = 0;
  SensorReadings sensors;
  float valve[2] = {0.0f, 0.0f};
  int valve_writes = 0, mpc_requests = 0, kicks = 0, stores = 0;
  std::deque<proto::CanFrame> system_in, plant_in, system_out, plant_out;
  ParameterRecord stored;
  bool has_stored = false;
  bool refuse_stored = false;
  std::vector<std::pair<proto::CanFrame, joint::FrameOutcome>> handled;
  uint32_t counter = 0;
  uint32_t counter_step = 10;
};

template <typename M>
proto::CanFrame frame(const M& m) {
  proto::CanFrame f;
  EXPECT_EQ(proto::encode(kNode, m, &f), proto::EncodeStatus::kOk);
  return f;
}

class JointAppTest : public ::testing::Test {
 protected:
  void boot() {
    const joint::ControllerConfig config;  // the firmware's: the table's defaults
    ASSERT_EQ(app_.boot(config, joint::JointNodeSettings{}), joint::ConfigError::kOk);
  }
  // Sensors of a joint at rest at 0 rad, 20 kPa in both bladders.
  void at_rest() {
    port_.sensors.pressure_fresh = true;
    port_.sensors.pressure_kPa[0] = port_.sensors.pressure_kPa[1] = 20.0f;
    port_.sensors.imu_fresh = true;
    port_.sensors.imu.accel_x_m_per_s2 = 0.0f;
    port_.sensors.imu.accel_y_m_per_s2 = 9.80665f;
    port_.sensors.imu.gyro_z_rad_per_s = 0.0f;
  }
  void tick() {
    port_.now += 1000;
    app_.inner_tick();
  }
  // Bladders that answer their valves (100 kPa/s at full command), so the plant monitor sees healthy valves
  // where a test drives the joint hard for long.
  void tick_following_valves() {
    for (int i = 0; i < 2; ++i) {
      port_.sensors.pressure_kPa[i] =
          std::fmin(130.0f, std::fmax(0.0f, port_.sensors.pressure_kPa[i] + 0.1f * port_.valve[i]));
    }
    tick();
  }
  template <typename M>
  bool sent(M* out) {
    for (const proto::CanFrame& f : port_.system_out) {
      if (proto::decode(f, kNode, out) == proto::DecodeStatus::kOk) return true;
    }
    return false;
  }
  void arm_into_mpc() {
    proto::ArmRequest arm;
    arm.action = proto::ArmAction::kArm;
    proto::SetMode mode;
    mode.mode = proto::ControlMode::kMpc;
    port_.system_in.push_back(frame(arm));
    port_.system_in.push_back(frame(mode));
  }

  FakePort port_;
  std::unique_ptr<joint::JointController> controller_ = std::make_unique<joint::JointController>();
  JointApp app_{&port_, controller_.get()};
};

TEST_F(JointAppTest, ATickAnswersTheBusWritesTheValvesAndKicksTheWatchdog) {
  boot();
  at_rest();
  port_.system_in.push_back(frame(proto::VersionRequest{}));
  tick();
  proto::VersionReply reply;
  EXPECT_TRUE(sent(&reply));
  EXPECT_EQ(reply.protocol_major, proto::kProtocolVersionMajor);
  proto::Heartbeat hb;
  EXPECT_TRUE(sent(&hb));  // the first tick sends the first heartbeat
  EXPECT_EQ(port_.valve_writes, 1);
  EXPECT_EQ(port_.valve[0], -1.0f);  // idle: vent
  ASSERT_EQ(port_.plant_out.size(), 1u);  // the same command as a plant I/O frame
  proto::ValveCommand v;
  ASSERT_EQ(proto::decode(port_.plant_out.front(), kNode, &v), proto::DecodeStatus::kOk);
  EXPECT_EQ(v.valve_0, -1.0f);
  EXPECT_EQ(port_.kicks, 1);
  EXPECT_EQ(app_.stats().ticks, 1u);
  // Five counter reads 10 counts apart (the tick's start and the end of its four phases), 4 units per count.
  EXPECT_EQ(app_.stats().tick_work_max, 4u * 10u * 4u);
  const TickProfile& w = app_.stats().worst_ticks[0];
  EXPECT_EQ(w.tick, 0u);
  EXPECT_EQ(w.work, 160u);
  EXPECT_EQ(w.plant_rx_work, 40u);
  EXPECT_EQ(w.system_rx_work, 40u);
  EXPECT_EQ(w.control_work, 40u);
  EXPECT_EQ(w.tx_work, 40u);
  EXPECT_EQ(w.plant_frames, 0u);
  EXPECT_EQ(w.system_frames, 1u);
  // The version reply, the heartbeat, the telemetry pair (100 Hz by default) and the valve command.
  EXPECT_EQ(w.frames_sent, port_.system_out.size() + port_.plant_out.size());
  EXPECT_EQ(w.frames_sent, 5u);
  EXPECT_EQ(w.events, kTickHeartbeat | kTickTelemetry);
}

TEST_F(JointAppTest, TheLongestTicksAreKeptLongestFirstWithWhatTheyDid) {
  boot();
  at_rest();
  const uint32_t steps[] = {10, 30, 5, 20, 25, 1};
  for (uint32_t step : steps) {
    port_.counter_step = step;
    tick();
  }
  const TickProfile* w = app_.stats().worst_ticks;
  static_assert(kWorstTicks == 4, "the ranks below");
  const uint32_t expected_ticks[] = {1, 4, 3, 0};  // steps 30, 25, 20, 10
  for (int r = 0; r < kWorstTicks; ++r) {
    EXPECT_EQ(w[r].tick, expected_ticks[r]) << "rank " << r;
    EXPECT_EQ(w[r].work, 4u * 4u * steps[expected_ticks[r]]) << "rank " << r;
    EXPECT_EQ(w[r].plant_rx_work + w[r].system_rx_work + w[r].control_work + w[r].tx_work, w[r].work);
  }
  EXPECT_EQ(app_.stats().tick_work_max, w[0].work);
  // Tick 0 sent the first heartbeat and telemetry; tick 4 neither (telemetry every 10 ms).
  EXPECT_EQ(w[3].events & (kTickHeartbeat | kTickTelemetry), kTickHeartbeat | kTickTelemetry);
  EXPECT_EQ(w[1].events & (kTickHeartbeat | kTickTelemetry), 0u);
}

TEST_F(JointAppTest, ALockstepTickTimesTheTickAndStopsTheDrainBehindIt) {
  boot();
  proto::PressureSample p;
  p.pressure_0_kPa = 31.0f;
  p.pressure_1_kPa = 32.0f;
  proto::LockstepTick t;
  t.sequence = 0;
  t.time_us = 5000;
  port_.plant_in.push_back(frame(p));
  port_.plant_in.push_back(frame(t));
  proto::PressureSample next = p;
  next.pressure_0_kPa = 99.0f;
  port_.plant_in.push_back(frame(next));  // the next tick's sample
  port_.now = 123456789;                  // not used in lockstep
  app_.inner_tick();
  EXPECT_EQ(app_.stats().lockstep_ticks, 1u);
  EXPECT_EQ(app_.node().controller().status().pressure_kPa[0], 31.0f);
  EXPECT_EQ(port_.plant_in.size(), 1u);
  t.time_us = 6000;
  port_.plant_in.push_back(frame(t));
  app_.inner_tick();
  EXPECT_EQ(app_.node().controller().status().pressure_kPa[0], 99.0f);
  EXPECT_EQ(app_.stats().tick_overruns, 0u);
}

TEST_F(JointAppTest, TheMpcRunsInItsOwnContextAndItsResultAppliesAtTheNextTick) {
  boot();
  at_rest();
  for (int i = 0; i < 20; ++i) tick();
  arm_into_mpc();
  tick();
  ASSERT_EQ(app_.node().controller().status().state, joint::JointState::kClosedLoop);
  EXPECT_EQ(port_.mpc_requests, 1);
  EXPECT_EQ(app_.mailbox().state(), MpcMailbox::State::kRequested);
  app_.mpc_work();  // the low-priority context
  EXPECT_EQ(app_.mailbox().state(), MpcMailbox::State::kDone);
  EXPECT_EQ(app_.stats().mpc_work.count(), 1u);
  const uint32_t solves = app_.node().controller().status().mpc_solves;
  tick();
  EXPECT_EQ(app_.stats().mpc_applied, 1u);
  EXPECT_EQ(app_.node().controller().status().mpc_solves, solves + 1);
  EXPECT_FALSE(app_.mailbox().busy());
  app_.mpc_work();  // nothing posted: no solve
  EXPECT_EQ(app_.stats().mpc_work.count(), 1u);
}

TEST_F(JointAppTest, AStepDueWhileTheLastSolveRunsIsAnOverrunInTheHeartbeat) {
  boot();
  at_rest();
  for (int i = 0; i < 20; ++i) tick();
  arm_into_mpc();
  tick();  // request 1
  for (int i = 0; i < 3; ++i) tick();  // request 2 falls due, the MPC context never ran
  EXPECT_EQ(app_.stats().mpc_overruns, 1u);
  EXPECT_EQ(app_.node().counters().overruns, 1u);
  port_.system_out.clear();
  for (int i = 0; i < 100; ++i) tick();  // the next heartbeat
  proto::Heartbeat hb;
  ASSERT_TRUE(sent(&hb));
  EXPECT_TRUE(hb.loop_overrun);
}

// Budget exhaustion (issue 11): with the smallest work budget and a far goal, the solves after the step end
// early by design. The MPC context still finishes every solve before the next one falls due (no MPC overrun),
// the inner tick keeps running, the plan applied is the solver's best feasible one, and the event is counted
// by the controller and the app and flagged in the next heartbeat (and only in that one).
TEST_F(JointAppTest, AnExhaustedBudgetIsCountedAndFlaggedInTheHeartbeatWithoutAnOverrun) {
  joint::ControllerConfig config;
  config.mpc_settings.work_budget = control::mpc::kMinimumWorkBudget;
  config.mpc_settings.max_iterations = 1000;
  ASSERT_EQ(app_.boot(config, joint::JointNodeSettings{}), joint::ConfigError::kOk);
  at_rest();
  for (int i = 0; i < 20; ++i) tick();
  arm_into_mpc();
  proto::Setpoint goal;
  goal.theta_goal_rad = 1.0f;
  goal.stiffness_pressure_kPa = 60.0f;
  port_.system_in.push_back(frame(goal));
  for (int i = 0; i < 60; ++i) {
    tick_following_valves();
    app_.mpc_work();  // the MPC context runs between ticks: each solve ends before the next one is due
  }
  ASSERT_EQ(app_.node().controller().status().state, joint::JointState::kClosedLoop);
  const uint32_t exhausted = app_.stats().mpc_budget_exhausted;
  EXPECT_GT(exhausted, 0u);
  EXPECT_EQ(app_.node().controller().status().mpc_budget_exhausted, exhausted);
  EXPECT_EQ(app_.stats().mpc_overruns, 0u);
  EXPECT_EQ(app_.stats().ticks, 80u);
  EXPECT_GT(app_.stats().mpc_applied, 15u);
  // The desired pressures stay within the hard box whatever the solves did.
  for (const float p : app_.node().controller().status().desired_pressure_kPa) {
    EXPECT_GE(p, static_cast<float>(config.mpc_limits.pressure_min_kPa));
    EXPECT_LE(p, static_cast<float>(config.mpc_limits.pressure_max_kPa));
  }
  port_.system_out.clear();
  for (int i = 0; i < 100; ++i) {  // the next heartbeat
    tick_following_valves();
    app_.mpc_work();
  }
  proto::Heartbeat hb;
  ASSERT_TRUE(sent(&hb));
  EXPECT_TRUE(hb.mpc_budget_exhausted);
  EXPECT_FALSE(hb.loop_overrun);
  EXPECT_EQ(app_.stats().mpc_overruns, 0u);
  // The flag is cleared once a heartbeat went out: it says whether a solve ran out since the last one.
  const uint32_t before = app_.stats().mpc_budget_exhausted;
  port_.system_out.clear();
  for (int i = 0; i < 100; ++i) {
    tick_following_valves();
    app_.mpc_work();
  }
  ASSERT_TRUE(sent(&hb));
  EXPECT_EQ(hb.mpc_budget_exhausted, app_.stats().mpc_budget_exhausted != before);
}

TEST_F(JointAppTest, ALateInnerTickIsCountedAsAnOverrun) {
  boot();
  at_rest();
  tick();
  port_.now += 2000;  // 3 ms after the last tick
  app_.inner_tick();
  EXPECT_EQ(app_.stats().tick_overruns, 1u);
}

TEST_F(JointAppTest, ParameterFramesWaitForTheMpcAndAcceptedSetsAreStored) {
  boot();
  at_rest();
  for (int i = 0; i < 20; ++i) tick();
  arm_into_mpc();
  tick();
  ASSERT_TRUE(app_.mailbox().busy());
  proto::ParamRequest get;
  get.op = proto::ParamOp::kGet;
  get.param_id = kTelemetryRateId;
  port_.system_in.push_back(frame(get));
  port_.system_in.push_back(frame(proto::VersionRequest{}));
  port_.system_out.clear();
  tick();
  proto::ParamResponse response;
  proto::VersionReply version;
  EXPECT_FALSE(sent(&response));
  EXPECT_FALSE(sent(&version));  // nothing overtakes the held parameter frame
  EXPECT_EQ(app_.stats().param_frames_deferred, 1u);
  app_.mpc_work();
  tick();
  EXPECT_TRUE(sent(&response));
  EXPECT_TRUE(sent(&version));

  // Disarmed, a set is accepted and stored from the background context.
  proto::ArmRequest disarm;
  disarm.action = proto::ArmAction::kDisarm;
  port_.system_in.push_back(frame(disarm));
  tick();
  app_.mpc_work();
  tick();
  proto::ParamRequest set;
  set.op = proto::ParamOp::kSet;
  set.param_id = kTelemetryRateId;
  set.value = 50.0f;
  port_.system_in.push_back(frame(set));
  tick();
  EXPECT_EQ(port_.stores, 0);
  app_.background();
  EXPECT_EQ(port_.stores, 1);
  bool found = false;
  for (int i = 0; i < port_.stored.count; ++i) {
    if (port_.stored.entries[i].id == kTelemetryRateId) {
      found = true;
      EXPECT_EQ(port_.stored.entries[i].value, 50.0f);
    }
  }
  EXPECT_TRUE(found);
  app_.background();
  EXPECT_EQ(port_.stores, 1);  // only after a set
}

// Only what differs from the defaults is stored, any writable parameter (not only the old 17), and a new app
// booted from that record runs with it.
TEST_F(JointAppTest, ChangedParametersAreStoredAndSurviveARestart) {
  boot();
  at_rest();
  tick();
  const uint16_t gate_id = 145;  // filter.innovation_gate_chi2, persisted since every writable one is
  const uint16_t budget_id = 126;  // mpc.work_budget
  ASSERT_NE(joint::find_parameter(gate_id), nullptr);
  ASSERT_NE(joint::find_parameter(budget_id), nullptr);
  const std::pair<uint16_t, float> sets[] = {{gate_id, 20.0f}, {budget_id, 250000.0f}, {kTelemetryRateId, 50.0f}};
  for (const auto& [id, value] : sets) {
    proto::ParamRequest set;
    set.op = proto::ParamOp::kSet;
    set.param_id = id;
    set.value = value;
    port_.system_in.push_back(frame(set));
    tick();
  }
  app_.background();
  ASSERT_GE(port_.stores, 1);
  ASSERT_EQ(port_.stored.count, 3);  // the three changed ones, nothing at its default
  for (int i = 0; i < port_.stored.count; ++i) {
    bool expected = false;
    for (const auto& [id, value] : sets) {
      if (port_.stored.entries[i].id == id) {
        expected = true;
        EXPECT_EQ(port_.stored.entries[i].value, value) << id;
      }
    }
    EXPECT_TRUE(expected) << port_.stored.entries[i].id;
  }
  // Setting one back to its default removes it from the record.
  proto::ParamRequest reset;
  reset.op = proto::ParamOp::kSet;
  reset.param_id = budget_id;
  reset.value = static_cast<float>(joint::find_parameter(budget_id)->default_value);
  port_.system_in.push_back(frame(reset));
  tick();
  app_.background();
  EXPECT_EQ(port_.stored.count, 2);

  FakePort restarted;
  restarted.has_stored = true;
  restarted.stored = port_.stored;
  auto controller = std::make_unique<joint::JointController>();
  JointApp app(&restarted, controller.get());
  ASSERT_EQ(app.boot(joint::ControllerConfig{}, joint::JointNodeSettings{}), joint::ConfigError::kOk);
  EXPECT_EQ(app.stored_params(), proto::StoredParams::kApplied);
  EXPECT_EQ(controller->config().filter.gates.innovation_gate_chi2, 20.0f);
  EXPECT_EQ(controller->config().mpc_settings.work_budget, joint::ControllerConfig{}.mpc_settings.work_budget);
  float rate = 0.0f;
  ASSERT_TRUE(app.node().get_param(kTelemetryRateId, &rate));
  EXPECT_EQ(rate, 50.0f);
}

TEST_F(JointAppTest, StoredParametersAreAppliedAtBoot) {
  port_.has_stored = true;
  port_.stored.count = 2;
  port_.stored.entries[0] = {kTelemetryRateId, 20.0f};
  port_.stored.entries[1] = {9999, 1.0f};  // unknown id: skipped
  boot();
  float v = 0.0f;
  ASSERT_TRUE(app_.node().get_param(kTelemetryRateId, &v));
  EXPECT_EQ(v, 20.0f);
  EXPECT_EQ(app_.stats().params_restored, 1u);
  tick();
  proto::Heartbeat hb;
  ASSERT_TRUE(sent(&hb));
  EXPECT_EQ(hb.stored_params, proto::StoredParams::kPartlyApplied);
}

TEST_F(JointAppTest, EveryHeartbeatSaysWhatBecameOfTheStoredParameters) {
  struct Case {
    bool stored, refused;
    proto::StoredParams expected;
    float telemetry_rate_hz;
  };
  const float default_rate = static_cast<float>(joint::JointNodeSettings{}.telemetry_rate_hz);
  for (const Case c : {Case{false, false, proto::StoredParams::kNone, default_rate},
                       Case{true, false, proto::StoredParams::kApplied, 20.0f},
                       Case{true, true, proto::StoredParams::kRefused, default_rate}}) {
    FakePort port;
    port.has_stored = c.stored;
    port.refuse_stored = c.refused;
    port.stored.count = 1;
    port.stored.entries[0] = {joint::find_parameter("telemetry_rate_hz")->bus_id, 20.0f};
    auto controller = std::make_unique<joint::JointController>();
    JointApp app(&port, controller.get());
    const joint::ControllerConfig config;
    ASSERT_EQ(app.boot(config, joint::JointNodeSettings{}), joint::ConfigError::kOk);
    EXPECT_EQ(app.stored_params(), c.expected);
    float v = 0.0f;
    ASSERT_TRUE(app.node().get_param(joint::find_parameter("telemetry_rate_hz")->bus_id, &v));
    EXPECT_EQ(v, c.telemetry_rate_hz);  // refused: the defaults
    int heartbeats = 0;
    for (int i = 0; i < 250; ++i) {  // 250 ms: three heartbeats
      port.now += 1000;
      app.inner_tick();
    }
    for (const proto::CanFrame& f : port.system_out) {
      proto::Heartbeat hb;
      if (proto::decode(f, kNode, &hb) != proto::DecodeStatus::kOk) continue;
      ++heartbeats;
      EXPECT_EQ(hb.stored_params, c.expected);
    }
    EXPECT_GE(heartbeats, 2);
  }
}

// The host board's schedule: the due step is solved inside the tick and applied at once, exactly as
// JointController::tick does it (the in-process closed loop), with the mailbox never used.
TEST_F(JointAppTest, TheInlineScheduleIsTheCombinedTickBitForBit) {
  FakePort port;
  auto controller = std::make_unique<joint::JointController>();
  JointApp app(&port, controller.get(), MpcSchedule::kInline);
  auto reference = std::make_unique<joint::JointController>();
  const joint::ControllerConfig config;
  ASSERT_EQ(app.boot(config, joint::JointNodeSettings{}), joint::ConfigError::kOk);
  ASSERT_EQ(reference->configure(config), joint::ConfigError::kOk);
  port.sensors = port_.sensors;
  port.sensors.pressure_fresh = port.sensors.imu_fresh = true;
  port.sensors.pressure_kPa[0] = port.sensors.pressure_kPa[1] = 20.0f;
  port.sensors.imu.accel_y_m_per_s2 = 9.80665f;
  proto::ArmRequest arm;
  arm.action = proto::ArmAction::kArm;
  proto::SetMode mode;
  mode.mode = proto::ControlMode::kMpc;
  int mpc_ticks = 0;
  for (int k = 1; k <= 200; ++k) {
    port.now = static_cast<uint64_t>(k) * 1000u;
    if (k == 20) {
      port.system_in.push_back(frame(arm));
      port.system_in.push_back(frame(mode));
      ASSERT_EQ(reference->arm(port.now), joint::CommandStatus::kAccepted);
      ASSERT_EQ(reference->set_mode(static_cast<uint8_t>(joint::ControlMode::kPositionStiffnessMpc), port.now),
                joint::CommandStatus::kAccepted);
    }
    joint::TickInputs in;
    in.now_us = port.now;
    in.pressure_fresh = in.imu_fresh = true;
    in.pressure_kPa[0] = in.pressure_kPa[1] = 20.0f;
    in.imu = port.sensors.imu;
    app.inner_tick();
    const joint::TickOutputs expected = reference->tick(in);
    const joint::TickOutputs& got = app.last_outputs();
    ASSERT_EQ(std::memcmp(got.valve_command, expected.valve_command, sizeof expected.valve_command), 0) << k;
    ASSERT_EQ(std::memcmp(got.desired_pressure_kPa, expected.desired_pressure_kPa,
                          sizeof expected.desired_pressure_kPa), 0) << k;
    ASSERT_EQ(got.mpc_ran, expected.mpc_ran) << k;
    if (got.mpc_ran) ++mpc_ticks;
    EXPECT_FALSE(app.mailbox().busy());
  }
  EXPECT_GT(mpc_ticks, 10);
  EXPECT_EQ(port.mpc_requests, 0);
  EXPECT_EQ(app.stats().mpc_work.count(), static_cast<uint32_t>(mpc_ticks));
  EXPECT_EQ(app.node().controller().status().state, reference->status().state);
  EXPECT_EQ(app.node().controller().status().latched_faults, reference->status().latched_faults);
}

TEST_F(JointAppTest, ThePortHearsTheVerdictOnEverySystemFrame) {
  boot();
  proto::ArmRequest arm;
  arm.action = proto::ArmAction::kArm;
  port_.system_in.push_back(frame(arm));  // refused: booting or no fresh sensors yet? either way a verdict
  proto::CanFrame garbage;
  garbage.id = static_cast<uint32_t>(kNode) << 5 | proto::Setpoint::kCommand;
  garbage.dlc = 2;
  port_.system_in.push_back(garbage);
  tick();
  ASSERT_EQ(port_.handled.size(), 2u);
  EXPECT_EQ(port_.handled[0].first.id, frame(arm).id);
  EXPECT_EQ(port_.handled[1].second, joint::FrameOutcome::kMalformed);
}

// A burst bigger than the bound: kMaxSystemFramesPerTick frames a tick, in the order they came, none lost while
// the port's ring holds them.
TEST_F(JointAppTest, ABurstOfSystemFramesIsHandledABoundedNumberPerTickInOrder) {
  static_assert(kMaxSystemFramesPerTick >= 2, "an operator heartbeat and a command sent together act together");
  boot();
  at_rest();
  tick();
  constexpr int kBurst = 8;  // what the bus carries in one tick
  for (int i = 0; i < kBurst; ++i) {
    proto::ParamRequest get;
    get.op = proto::ParamOp::kGet;
    get.param_id = static_cast<uint16_t>(i);
    port_.system_in.push_back(frame(get));
  }
  port_.handled.clear();
  int ticks = 0;
  while (!port_.system_in.empty() || ticks == 0) {
    const std::size_t before = port_.handled.size();
    tick();
    ++ticks;
    const std::size_t handled = port_.handled.size() - before;
    const std::size_t expected = std::min<std::size_t>(kMaxSystemFramesPerTick, kBurst - before);
    EXPECT_EQ(handled, expected) << "tick " << ticks;
    ASSERT_LE(ticks, kBurst);
  }
  constexpr int kPerTick = static_cast<int>(kMaxSystemFramesPerTick);
  EXPECT_EQ(ticks, (kBurst + kPerTick - 1) / kPerTick);
  ASSERT_EQ(port_.handled.size(), static_cast<std::size_t>(kBurst));
  for (int i = 0; i < kBurst; ++i) {
    proto::ParamRequest got;
    ASSERT_EQ(proto::decode(port_.handled[i].first, kNode, &got), proto::DecodeStatus::kOk);
    EXPECT_EQ(got.param_id, i) << "frame " << i;
  }
  // Every request was answered, in order.
  std::vector<uint16_t> answered;
  for (const proto::CanFrame& f : port_.system_out) {
    proto::ParamResponse r;
    if (proto::decode(f, kNode, &r) == proto::DecodeStatus::kOk) answered.push_back(r.param_id);
  }
  ASSERT_EQ(answered.size(), static_cast<std::size_t>(kBurst));
  for (int i = 0; i < kBurst; ++i) EXPECT_EQ(answered[i], i);
}

// An operator heartbeat and a command sent together take effect on the same tick.
TEST_F(JointAppTest, AnOperatorHeartbeatAndACommandActOnTheSameTick) {
  boot();
  at_rest();
  for (int i = 0; i < 20; ++i) tick();
  port_.system_in.push_back(frame(proto::OperatorHeartbeat{}));
  proto::ArmRequest arm;
  arm.action = proto::ArmAction::kArm;
  port_.system_in.push_back(frame(arm));
  port_.handled.clear();
  tick();
  EXPECT_TRUE(port_.system_in.empty());
  EXPECT_EQ(port_.handled.size(), 2u);
  EXPECT_EQ(app_.node().controller().state_machine().state(), joint::JointState::kArmed);
}

}  // namespace
}  // namespace softjoint::fw::app
