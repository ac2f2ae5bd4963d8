#include "softjoint/joint/joint_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "linear_test_plant.hpp"

namespace softjoint::joint {
namespace {

using test::LinearTestPlant;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;

class JointControllerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // The round-number model of JointParams{} (symmetric bladders), not the identified one ControllerConfig{}
    // ships: the pressures expected below are this model's.
    config_.joint = model::JointParams{};
    config_.joint.stiffness_Nm_per_rad = 25.0;
    plant_.joint = config_.joint;
    ASSERT_EQ(controller_.configure(config_), ConfigError::kOk);
  }
  TickOutputs tick(TickInputs in) {
    last_ = controller_.tick(in);
    return last_;
  }
  // Runs the closed loop for `seconds`, refreshing the operator's sign of life every 100 ms.
  void run(double seconds, bool operator_present = true) {
    const int ticks = static_cast<int>(seconds * 1000.0 + 0.5);
    for (int k = 0; k < ticks; ++k) {
      now_us_ += 1000;
      if (operator_present && now_us_ % 100000 == 0) controller_.operator_alive(now_us_);
      tick(plant_.sense(now_us_));
      plant_.step(last_.valve_command, 1e-3);
    }
  }
  void arm_into(ControlMode mode) {
    run(0.01);
    ASSERT_EQ(controller_.arm(now_us_), CommandStatus::kAccepted);
    ASSERT_EQ(controller_.set_mode(static_cast<uint8_t>(mode), now_us_), CommandStatus::kAccepted);
  }
  static bool venting(const TickOutputs& out) { return out.valve_command[0] == -1.0f && out.valve_command[1] == -1.0f; }

  ControllerConfig config_;
  JointController controller_;
  LinearTestPlant plant_;
  TickOutputs last_;
  uint64_t now_us_ = 1000000;
};

TEST_F(JointControllerTest, ConfigureFinishesBootAndVentsWhileIdle) {
  EXPECT_EQ(controller_.status().state, JointState::kIdle);  // the status is assembled when asked for
  run(0.005);
  EXPECT_EQ(controller_.status().state, JointState::kIdle);
  EXPECT_TRUE(venting(last_));
}

TEST_F(JointControllerTest, InvalidConfigurationIsRefusedAndChangesNothing) {
  ControllerConfig bad = config_;
  bad.joint.inertia_kg_m2 = -1.0;
  EXPECT_EQ(controller_.configure(bad), ConfigError::kJointModel);
  bad = config_;
  bad.mpc_limits.pressure_max_kPa = 300.0;  // beyond the compiled limit
  EXPECT_EQ(controller_.configure(bad), ConfigError::kLimits);
  bad = config_;
  bad.mpc_period_ticks = 0;
  EXPECT_EQ(controller_.configure(bad), ConfigError::kTiming);
  bad = config_;
  bad.pid.kp_per_kPa = -1.0f;
  EXPECT_EQ(controller_.configure(bad), ConfigError::kPid);
  bad = config_;
  bad.supervisor.over_pressure_kPa = 500.0f;
  EXPECT_EQ(controller_.configure(bad), ConfigError::kSupervisor);
  EXPECT_EQ(controller_.config().mpc_limits.pressure_max_kPa, config_.mpc_limits.pressure_max_kPa);
  EXPECT_STREQ(to_string(ConfigError::kLimits), "a limit exceeds the firmware's compiled limits");
}

TEST_F(JointControllerTest, ArmingIsRefusedUntilTheSensorsReport) {
  EXPECT_EQ(controller_.arm(now_us_), CommandStatus::kRefusedFaultStillActive);
  run(0.005);
  EXPECT_EQ(controller_.arm(now_us_), CommandStatus::kAccepted);
  EXPECT_EQ(controller_.configure(config_), ConfigError::kArmed);
}

TEST_F(JointControllerTest, MpcModeReachesTheAngleGoal) {
  arm_into(ControlMode::kPositionStiffnessMpc);
  ASSERT_EQ(controller_.set_setpoint(static_cast<float>(30.0 * kDegToRad), 40.0f, now_us_), CommandStatus::kAccepted);
  run(3.0);
  EXPECT_EQ(controller_.status().state, JointState::kClosedLoop);
  EXPECT_EQ(controller_.status().latched_faults, 0);
  EXPECT_NEAR(plant_.theta, 30.0 * kDegToRad, 1.0 * kDegToRad);
  EXPECT_NEAR(controller_.status().theta_rad, plant_.theta, 0.5 * kDegToRad);
  // About 333 solves per second (every third tick).
  EXPECT_NEAR(static_cast<double>(controller_.status().mpc_solves), 1000.0, 5.0);
  // Bladder 0 on the outside of the bend sits at the stiffness pressure.
  EXPECT_NEAR(plant_.p[0], 40.0, 5.0);
}

TEST_F(JointControllerTest, OutOfRangeSetpointsAreRefusedWithAReason) {
  EXPECT_EQ(controller_.set_setpoint(3.0f, 40.0f, now_us_), CommandStatus::kRefusedOutOfRange);
  EXPECT_EQ(controller_.set_setpoint(std::nanf(""), 40.0f, now_us_), CommandStatus::kRefusedOutOfRange);
  EXPECT_EQ(controller_.set_setpoint(0.1f, 500.0f, now_us_), CommandStatus::kRefusedOutOfRange);
  EXPECT_EQ(controller_.set_direct_pressures(10.0f, -5.0f, now_us_), CommandStatus::kRefusedOutOfRange);
  EXPECT_EQ(controller_.status().theta_goal_rad, 0.0f);
}

// The command ranges are checked in float (no double emulation on the M4F) with the double limits' verdicts:
// a float is accepted exactly when it is finite and lo <= double(it) <= hi. Swept over the floats next to every
// limit (limits that no float represents, which a plain float cast would round to one side, and one that a
// float does), the infinities, NaN and the float range's ends.
TEST_F(JointControllerTest, CommandRangesInFloatDecideExactlyAsTheDoubleLimits) {
  const auto reference = [](float x, double lo, double hi) {
    return std::isfinite(x) && static_cast<double>(x) >= lo && static_cast<double>(x) <= hi;
  };
  const auto near = [](double bound) {
    std::vector<float> xs;
    float f = static_cast<float>(bound);
    for (int i = 0; i < 3; ++i) f = std::nextafter(f, -INFINITY);
    for (int i = 0; i < 7; ++i, f = std::nextafter(f, INFINITY)) xs.push_back(f);
    return xs;
  };
  struct Limits {
    double theta_min_rad, theta_max_rad, ps_min_kPa, ps_max_kPa, p_min_kPa, p_max_kPa;
  };
  const control::mpc::MpcLimits& shipped = config_.mpc_limits;
  const Limits cases[] = {
      {shipped.theta_min_rad, shipped.theta_max_rad, config_.stiffness_limits.stiffness_pressure_min_kPa,
       config_.stiffness_limits.stiffness_pressure_max_kPa, shipped.pressure_min_kPa, shipped.pressure_max_kPa},
      {-1.0471975511965976, 1.0471975511965976, 10.3, 100.7, 0.1, 120.3},  // +-60 deg
      {-1.25, 0.75, 5.5, 64.0, 2.0, 96.0},                                  // float-exact limits
  };
  for (const Limits& l : cases) {
    ControllerConfig c = config_;
    c.mpc_limits.theta_min_rad = l.theta_min_rad;
    c.mpc_limits.theta_max_rad = l.theta_max_rad;
    c.stiffness_limits.stiffness_pressure_min_kPa = l.ps_min_kPa;
    c.stiffness_limits.stiffness_pressure_max_kPa = l.ps_max_kPa;
    c.mpc_limits.pressure_min_kPa = l.p_min_kPa;
    c.mpc_limits.pressure_max_kPa = l.p_max_kPa;
    auto owned = std::make_unique<JointController>();  // large (the MPC's matrices): not on the stack
    JointController& controller = *owned;
    ASSERT_EQ(controller.configure(c), ConfigError::kOk) << l.theta_max_rad;
    std::vector<float> specials = {0.0f, -0.0f, INFINITY, -INFINITY, std::nanf(""),
                                   std::numeric_limits<float>::max(), -std::numeric_limits<float>::max()};
    const auto sweep = [&](double lo, double hi) {
      std::vector<float> xs = specials;
      for (double b : {lo, hi}) {
        const std::vector<float> n = near(b);
        xs.insert(xs.end(), n.begin(), n.end());
      }
      return xs;
    };
    const float theta_ok = static_cast<float>(0.5 * (l.theta_min_rad + l.theta_max_rad));
    const float ps_ok = static_cast<float>(0.5 * (l.ps_min_kPa + l.ps_max_kPa));
    const float p_ok = static_cast<float>(0.5 * (l.p_min_kPa + l.p_max_kPa));
    int refused = 0, accepted = 0;
    for (float x : sweep(l.theta_min_rad, l.theta_max_rad)) {
      const bool want = reference(x, l.theta_min_rad, l.theta_max_rad);
      EXPECT_EQ(controller.set_setpoint(x, ps_ok, now_us_) == CommandStatus::kAccepted, want) << "theta " << x;
      (want ? accepted : refused) += 1;
    }
    for (float x : sweep(l.ps_min_kPa, l.ps_max_kPa)) {
      const bool want = reference(x, l.ps_min_kPa, l.ps_max_kPa);
      EXPECT_EQ(controller.set_setpoint(theta_ok, x, now_us_) == CommandStatus::kAccepted, want) << "P_S " << x;
      (want ? accepted : refused) += 1;
    }
    for (float x : sweep(l.p_min_kPa, l.p_max_kPa)) {
      const bool want = reference(x, l.p_min_kPa, l.p_max_kPa);
      EXPECT_EQ(controller.set_direct_pressures(x, p_ok, now_us_) == CommandStatus::kAccepted, want) << "P0 " << x;
      EXPECT_EQ(controller.set_direct_pressures(p_ok, x, now_us_) == CommandStatus::kAccepted, want) << "P1 " << x;
      (want ? accepted : refused) += 1;
    }
    EXPECT_GT(accepted, 10);  // the sweep straddles every limit
    EXPECT_GT(refused, 10);
  }
}

// A setpoint accepted while idle is not executed by a later arm: arming starts from a hold of where the joint is.
TEST_F(JointControllerTest, ArmingHoldsTheCurrentAngleAndForgetsEarlierSetpoints) {
  plant_.theta = 0.2;  // somewhere away from 0 and from the early goal
  run(0.5);
  ASSERT_EQ(controller_.set_setpoint(0.6f, 60.0f, now_us_), CommandStatus::kAccepted);
  ASSERT_EQ(controller_.set_direct_pressures(90.0f, 5.0f, now_us_), CommandStatus::kAccepted);
  const float theta_at_arm = controller_.status().theta_rad;
  const float mean_kPa = 0.5f * (controller_.status().pressure_kPa[0] + controller_.status().pressure_kPa[1]);
  ASSERT_EQ(controller_.arm(now_us_), CommandStatus::kAccepted);
  EXPECT_FLOAT_EQ(controller_.status().theta_goal_rad, theta_at_arm);
  EXPECT_FLOAT_EQ(controller_.status().stiffness_pressure_kPa, mean_kPa);
  ASSERT_EQ(controller_.set_mode(static_cast<uint8_t>(ControlMode::kPositionStiffnessMpc), now_us_),
            CommandStatus::kAccepted);
  run(2.0);
  EXPECT_EQ(controller_.status().state, JointState::kClosedLoop);
  EXPECT_FLOAT_EQ(controller_.status().theta_goal_rad, theta_at_arm);
  EXPECT_NEAR(plant_.theta, static_cast<double>(theta_at_arm), 2.0 * kDegToRad);  // not 0.6 rad
  // The direct pressures given while idle are forgotten too.
  ASSERT_EQ(controller_.set_mode(static_cast<uint8_t>(ControlMode::kDirectPressure), now_us_),
            CommandStatus::kAccepted);
  run(0.5);
  EXPECT_LT(plant_.p[0], 80.0);
}

// After an emergency stop, clear_faults and a new arm, the goal from before the stop is not driven to again.
TEST_F(JointControllerTest, ArmingAfterAFaultDoesNotReturnToTheOldGoal) {
  arm_into(ControlMode::kPositionStiffnessMpc);
  ASSERT_EQ(controller_.set_setpoint(0.5f, 40.0f, now_us_), CommandStatus::kAccepted);
  run(2.0);
  ASSERT_NEAR(plant_.theta, 0.5, 2.0 * kDegToRad);
  controller_.emergency_stop();
  run(3.0);  // vented: the joint falls back towards its rest angle
  ASSERT_EQ(controller_.reset_faults(now_us_), CommandStatus::kAccepted);
  run(0.01);
  const float theta_at_arm = controller_.status().theta_rad;
  ASSERT_LT(theta_at_arm, 0.4f);
  ASSERT_EQ(controller_.arm(now_us_), CommandStatus::kAccepted);
  ASSERT_EQ(controller_.set_mode(static_cast<uint8_t>(ControlMode::kPositionStiffnessMpc), now_us_),
            CommandStatus::kAccepted);
  run(2.0);
  EXPECT_FLOAT_EQ(controller_.status().theta_goal_rad, theta_at_arm);
  EXPECT_LT(plant_.theta, 0.4);
}

TEST_F(JointControllerTest, DirectPressureModeTracksThePressures) {
  arm_into(ControlMode::kDirectPressure);
  ASSERT_EQ(controller_.set_direct_pressures(60.0f, 30.0f, now_us_), CommandStatus::kAccepted);
  run(2.0);
  EXPECT_NEAR(plant_.p[0], 60.0, 1.0);
  EXPECT_NEAR(plant_.p[1], 30.0, 1.0);
}

TEST_F(JointControllerTest, CommandTimeoutVentsWithinTwoTicksAndLatches) {
  arm_into(ControlMode::kDirectPressure);
  controller_.set_direct_pressures(60.0f, 60.0f, now_us_);
  const uint64_t last_command = now_us_;
  run(0.4, /*operator_present=*/false);
  EXPECT_EQ(controller_.status().latched_faults, 0);
  // The timeout is 0.5 s: step tick by tick until it passes, then at most two more ticks may not vent.
  while (now_us_ - last_command <= 500000) run(0.001, false);
  run(0.002, false);
  EXPECT_TRUE(venting(last_));
  EXPECT_EQ(controller_.status().state, JointState::kFault);
  EXPECT_TRUE(controller_.status().latched_faults & kFaultCommandTimeout);
  // It stays latched until an explicit reset.
  controller_.operator_alive(now_us_);
  run(0.01);
  EXPECT_EQ(controller_.status().state, JointState::kFault);
  EXPECT_EQ(controller_.arm(now_us_), CommandStatus::kRefusedFaultLatched);
  EXPECT_EQ(controller_.reset_faults(now_us_), CommandStatus::kAccepted);
  run(0.002);
  EXPECT_EQ(controller_.status().state, JointState::kIdle);
}

TEST_F(JointControllerTest, StalePressureSamplesVentWithinTwoTicks) {
  arm_into(ControlMode::kDirectPressure);
  controller_.set_direct_pressures(50.0f, 50.0f, now_us_);
  run(0.5);
  int ticks_until_vent = 0;
  for (; ticks_until_vent < 10; ++ticks_until_vent) {
    now_us_ += 1000;
    TickInputs in = plant_.sense(now_us_);
    in.pressure_fresh = false;  // the pressure sensors stopped
    if (venting(tick(in))) break;
  }
  // max_sensor_age_s = 3 ms: the fourth tick without a sample sees it stale and vents in that tick.
  EXPECT_LE(ticks_until_vent + 1, static_cast<int>(config_.supervisor.max_sensor_age_s * 1000.0f) + 2);
  EXPECT_TRUE(controller_.status().latched_faults & kFaultPressureStale);
  // The pressures come back, but the fault needs a reset.
  run(0.01);
  EXPECT_EQ(controller_.status().state, JointState::kFault);
  EXPECT_EQ(controller_.reset_faults(now_us_), CommandStatus::kAccepted);
}

// A spool stuck closed: the loop drives bladder 0 hard towards 90 kPa and its pressure does not move. The plant
// monitor's pressure-response bit latches and the valves vent in the very tick it is first reported, once
// armed; the bit stays active (the evidence stands), so a reset is refused while the spool is still stuck.
TEST_F(JointControllerTest, StuckValveLatchesThePressureResponseFaultAndVentsInTheSameTick) {
  arm_into(ControlMode::kDirectPressure);
  controller_.set_direct_pressures(50.0f, 50.0f, now_us_);
  run(0.5);
  ASSERT_EQ(controller_.status().latched_faults, 0);
  ASSERT_EQ(controller_.set_direct_pressures(90.0f, 50.0f, now_us_), CommandStatus::kAccepted);
  int latched_at = -1;
  for (int k = 0; k < 500 && latched_at < 0; ++k) {
    now_us_ += 1000;
    TickInputs in = plant_.sense(now_us_);
    in.pressure_kPa[0] += (k % 2 == 0) ? 0.05f : -0.05f;  // a real sensor's noise: the reading is not frozen
    const TickOutputs out = tick(in);
    if (controller_.status().latched_faults != 0) {
      EXPECT_EQ(controller_.status().latched_faults, kFaultPressureResponse);
      latched_at = k;
      EXPECT_TRUE(venting(out));  // in the tick the bit first appears
      EXPECT_EQ(controller_.status().state, JointState::kFault);
    }
    const float stuck[2] = {0.0f, out.valve_command[1]};
    plant_.step(stuck, 1e-3);
  }
  const PlantMonitorParams& m = config_.supervisor.monitor;
  ASSERT_GE(latched_at, 0);
  // At least the settle time and one window, plus the ticks the PID needs to reach the hard command.
  EXPECT_GE(latched_at + 1, static_cast<int>(std::lround((m.response_settle_s + m.response_window_s) * 1000.0f)));
  EXPECT_LE(latched_at + 1, static_cast<int>(std::lround((m.response_settle_s + m.response_window_s) * 1000.0f)) + 5);
  EXPECT_EQ(controller_.reset_faults(now_us_), CommandStatus::kRefusedFaultStillActive);
}

// A dead sensor node: the IMU stops two ticks before the pressures (its last frame came earlier). The IMU's fault
// vents first, and the pressures' staleness is latched beside it in the fault state.
TEST_F(JointControllerTest, StreamsThatStopApartAreAllLatched) {
  arm_into(ControlMode::kDirectPressure);
  controller_.set_direct_pressures(50.0f, 50.0f, now_us_);
  run(0.5);
  for (int k = 0; k < 20; ++k) {
    now_us_ += 1000;
    TickInputs in = plant_.sense(now_us_);
    in.imu_fresh = false;
    in.pressure_fresh = k < 2;
    tick(in);
  }
  EXPECT_EQ(controller_.status().state, JointState::kFault);
  EXPECT_EQ(controller_.status().latched_faults & (kFaultImuStale | kFaultPressureStale),
            kFaultImuStale | kFaultPressureStale);
  // Idle after a reset, missing streams keep arm() refused but latch nothing.
  run(0.01);
  ASSERT_EQ(controller_.reset_faults(now_us_), CommandStatus::kAccepted);
  run(0.002);
  ASSERT_EQ(controller_.status().state, JointState::kIdle);
  for (int k = 0; k < 20; ++k) {
    now_us_ += 1000;
    TickInputs in = plant_.sense(now_us_);
    in.imu_fresh = false;
    tick(in);
  }
  EXPECT_EQ(controller_.status().latched_faults, 0);
  EXPECT_EQ(controller_.arm(now_us_), CommandStatus::kRefusedFaultStillActive);
}

// At the pressure limit in force the valve may not fill, whatever the loop asks: here its integral, built up
// while the bladder read 5 kPa low, would go on filling past the limit (the soak's baseline-mode overshoot).
TEST_F(JointControllerTest, NoFillingAtThePressureLimit) {
  arm_into(ControlMode::kDirectPressure);
  const float limit = static_cast<float>(config_.mpc_limits.pressure_max_kPa);
  ASSERT_EQ(controller_.set_direct_pressures(limit, limit, now_us_), CommandStatus::kAccepted);
  // The readings creep up 0.02 kPa a tick: a bladder that answers its valve (the plant monitor's pressure-response
  // check sees a pressure that does not move under a hard command as a stuck valve).
  int tick_count = 0;
  auto hold = [&](float reading0_kPa, int ticks, bool creeping = false) {
    for (int k = 0; k < ticks; ++k) {
      now_us_ += 1000;
      TickInputs in = plant_.sense(now_us_);
      const float creep = 0.02f * static_cast<float>(tick_count++);
      in.pressure_kPa[0] = reading0_kPa + (creeping ? creep : 0.0f);
      in.pressure_kPa[1] = limit - 60.0f + creep;
      tick(in);
      ASSERT_EQ(controller_.status().state, JointState::kClosedLoop);
    }
  };
  hold(limit - 11.0f, 300, true);           // 11 -> 5 kPa low
  ASSERT_GT(last_.valve_command[0], 0.5f);  // the integral filling hard
  hold(limit + 0.5f, 1);
  EXPECT_LE(last_.valve_command[0], 0.0f) << "at the limit, with the integral still positive";
  // Above it, at least in proportion to the excess: halfway to the over-pressure trip, half open to vent.
  const float trip = config_.supervisor.over_pressure_kPa;
  hold(0.5f * (limit + trip), 1);
  EXPECT_LE(last_.valve_command[0], -0.5f + 1e-5f);
  hold(trip - 0.01f, 1);
  EXPECT_LE(last_.valve_command[0], -0.99f);
  EXPECT_GT(last_.valve_command[1], 0.0f);  // the other bladder, far below its limit, fills
  hold(limit - 0.5f, 1);
  EXPECT_GT(last_.valve_command[0], 0.0f);  // below the limit the loop is itself again
}

// The loop compares the float reading with a float threshold derived from the double P_max at configure():
// the same verdict as the double comparison, to the last bit, for a P_max that is not a float.
TEST_F(JointControllerTest, TheFillingLimitIsThePressureLimitToTheLastBit) {
  const double limit_kPa = 100.1;  // between two floats
  config_.mpc_limits.pressure_max_kPa = limit_kPa;
  // The readings below jump by kPa in one tick; the shipped derivative on the measurement would answer that jump
  // (a vent command) and hide what this test looks at, the integral's filling at the limit.
  config_.pid.kd_s_per_kPa = 0.0f;
  ASSERT_EQ(controller_.configure(config_), ConfigError::kOk);
  float at_or_above = static_cast<float>(limit_kPa);
  if (static_cast<double>(at_or_above) < limit_kPa) at_or_above = std::nextafter(at_or_above, 200.0f);
  const float below = std::nextafter(at_or_above, 0.0f);
  ASSERT_LT(static_cast<double>(below), limit_kPa);
  ASSERT_GT(static_cast<double>(at_or_above), limit_kPa);
  arm_into(ControlMode::kDirectPressure);
  ASSERT_EQ(controller_.set_direct_pressures(below, below, now_us_), CommandStatus::kAccepted);
  int tick_count = 0;
  auto hold = [&](float reading0_kPa, int ticks, bool creeping = false) {
    for (int k = 0; k < ticks; ++k) {
      now_us_ += 1000;
      TickInputs in = plant_.sense(now_us_);
      const float creep = 0.02f * static_cast<float>(tick_count++);  // a bladder that answers its valve
      in.pressure_kPa[0] = reading0_kPa + (creeping ? creep : 0.0f);
      in.pressure_kPa[1] = 40.0f + creep;
      tick(in);
      ASSERT_EQ(controller_.status().state, JointState::kClosedLoop);
    }
  };
  hold(below - 11.0f, 300, true);  // the integral fills hard
  hold(below, 1);
  EXPECT_GT(last_.valve_command[0], 0.0f) << "on the goal, a float below P_max: the integral still fills";
  hold(at_or_above, 1);
  EXPECT_LE(last_.valve_command[0], 0.0f) << "the next float, above P_max: no filling";
}

TEST_F(JointControllerTest, OverPressureVentsInTheSameTick) {
  arm_into(ControlMode::kDirectPressure);
  controller_.set_direct_pressures(50.0f, 50.0f, now_us_);
  run(0.2);
  now_us_ += 1000;
  TickInputs in = plant_.sense(now_us_);
  in.pressure_kPa[1] = 149.0f;
  EXPECT_TRUE(venting(tick(in)));
  EXPECT_TRUE(controller_.status().latched_faults & kFaultOverPressure);
  // The reset is refused while the bladder is still over-pressured.
  EXPECT_EQ(controller_.reset_faults(now_us_), CommandStatus::kRefusedFaultStillActive);
}

TEST_F(JointControllerTest, NonFiniteImuSampleVentsInTheSameTick) {
  arm_into(ControlMode::kPositionStiffnessMpc);
  run(0.2);
  now_us_ += 1000;
  TickInputs in = plant_.sense(now_us_);
  in.imu.gyro_z_rad_per_s = std::nanf("");
  EXPECT_TRUE(venting(tick(in)));
  EXPECT_TRUE(controller_.status().latched_faults & kFaultNonFinite);
  EXPECT_TRUE(std::isfinite(controller_.status().theta_rad));
}

TEST_F(JointControllerTest, EmergencyStopVentsAtTheNextTick) {
  arm_into(ControlMode::kPositionStiffnessMpc);
  controller_.set_setpoint(0.3f, 40.0f, now_us_);
  run(0.5);
  EXPECT_FALSE(venting(last_));
  controller_.emergency_stop();
  run(0.001);
  EXPECT_TRUE(venting(last_));
  EXPECT_EQ(controller_.status().latched_faults, kFaultEmergencyStop);
}

TEST_F(JointControllerTest, BaselineModeReachesTheAngleGoal) {
  arm_into(ControlMode::kBaselineMpc);
  ASSERT_EQ(controller_.set_setpoint(static_cast<float>(-30.0 * kDegToRad), 40.0f, now_us_), CommandStatus::kAccepted);
  run(4.0);
  EXPECT_EQ(controller_.status().latched_faults, 0);
  EXPECT_NEAR(plant_.theta, -30.0 * kDegToRad, 1.5 * kDegToRad);
  // The antagonistic split keeps the pressure sum at 2 P_S.
  EXPECT_NEAR(plant_.p[0] + plant_.p[1], 80.0, 4.0);
  EXPECT_EQ(controller_.set_mode(200, now_us_), CommandStatus::kRefusedInvalidMode);
}

TEST_F(JointControllerTest, HoldPressuresModeKeepsThePressuresOfItsEntry) {
  arm_into(ControlMode::kDirectPressure);
  controller_.set_direct_pressures(70.0f, 35.0f, now_us_);
  run(1.5);
  ASSERT_EQ(controller_.set_mode(static_cast<uint8_t>(ControlMode::kHoldPressures), now_us_), CommandStatus::kAccepted);
  controller_.set_direct_pressures(10.0f, 10.0f, now_us_);  // ignored by this mode
  run(1.0);
  EXPECT_NEAR(plant_.p[0], 70.0, 1.5);
  EXPECT_NEAR(plant_.p[1], 35.0, 1.5);
}

}  // namespace
}  // namespace softjoint::joint
