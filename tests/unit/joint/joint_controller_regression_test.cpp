// Regressions found by fuzzing (issue 13): stored setpoints under changed limits, and time that steps back or
// jumps. Each test failed on the code before its fix.
#include <gtest/gtest.h>

#include <cmath>

#include "linear_test_plant.hpp"
#include "softjoint/joint/joint_controller.hpp"

namespace softjoint::joint {
namespace {

using test::LinearTestPlant;

class JointControllerRegressionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    config_.joint.stiffness_Nm_per_rad = 25.0;
    plant_.joint = config_.joint;
    ASSERT_EQ(controller_.configure(config_), ConfigError::kOk);
  }
  // One tick at now_us_ (which the caller may have moved anyhow) with the plant's samples.
  TickOutputs tick_at(uint64_t now_us) {
    last_ = controller_.tick(plant_.sense(now_us));
    plant_.step(last_.valve_command, 1e-3);
    return last_;
  }
  void run(double seconds) {
    const int ticks = static_cast<int>(seconds * 1000.0 + 0.5);
    for (int k = 0; k < ticks; ++k) {
      now_us_ += 1000;
      if (now_us_ % 100000 == 0) controller_.operator_alive(now_us_);
      tick_at(now_us_);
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

// Defect 1: 130/130 kPa accepted while idle survived a later pressure_max_kPa of 66 and drove the bladders to
// 134 kPa once armed in direct-pressure mode.
TEST_F(JointControllerRegressionTest, LoweredPressureLimitDiscardsAStoredDirectPressure) {
  run(0.01);
  ASSERT_EQ(controller_.set_direct_pressures(130.0f, 130.0f, now_us_), CommandStatus::kAccepted);
  ControllerConfig lower = config_;
  lower.mpc_limits.pressure_max_kPa = 66.0;
  lower.stiffness_limits.pressure_max_kPa = 66.0;
  lower.stiffness_limits.stiffness_pressure_max_kPa = 66.0;
  ASSERT_EQ(controller_.configure(lower), ConfigError::kOk);
  arm_into(ControlMode::kDirectPressure);
  run(2.0);
  EXPECT_EQ(controller_.status().latched_faults, 0);
  EXPECT_LE(controller_.status().desired_pressure_kPa[0], 66.0f);
  EXPECT_LE(controller_.status().desired_pressure_kPa[1], 66.0f);
  EXPECT_LT(plant_.p[0], 67.0);
  EXPECT_LT(plant_.p[1], 67.0);
  // The same frame after the change is refused, as before.
  EXPECT_EQ(controller_.set_direct_pressures(130.0f, 130.0f, now_us_), CommandStatus::kRefusedOutOfRange);
}

// A raised pressure minimum lifts the stored direct pressures too (the default 0/0 included).
TEST_F(JointControllerRegressionTest, RaisedPressureMinimumLiftsTheStoredDirectPressures) {
  ControllerConfig higher = config_;
  higher.mpc_limits.pressure_min_kPa = 20.0;
  higher.stiffness_limits.pressure_min_kPa = 20.0;
  higher.stiffness_limits.stiffness_pressure_min_kPa = 20.0;
  ASSERT_EQ(controller_.configure(higher), ConfigError::kOk);
  arm_into(ControlMode::kDirectPressure);
  run(0.01);
  EXPECT_GE(controller_.status().desired_pressure_kPa[0], 20.0f);
  EXPECT_GE(controller_.status().desired_pressure_kPa[1], 20.0f);
}

// Defect 2: a 1.2 rad goal accepted, theta_max lowered to 0.011 rad, armed in baseline mode: the joint drove to
// 1.2 rad.
TEST_F(JointControllerRegressionTest, LoweredAngleLimitDiscardsAStoredGoal) {
  run(0.01);
  ASSERT_EQ(controller_.set_setpoint(1.2f, 40.0f, now_us_), CommandStatus::kAccepted);
  ControllerConfig lower = config_;
  lower.mpc_limits.theta_max_rad = 0.011;
  ASSERT_EQ(controller_.configure(lower), ConfigError::kOk);
  EXPECT_LE(controller_.status().theta_goal_rad, 0.011f);
  arm_into(ControlMode::kBaselineMpc);
  run(3.0);
  EXPECT_EQ(controller_.status().latched_faults, 0);
  EXPECT_LE(controller_.status().theta_goal_rad, 0.011f);
  EXPECT_LT(plant_.theta, 0.1);
}

// A goal range that excludes 0 (possible from a parameter file): the stored goal moves inside it.
TEST_F(JointControllerRegressionTest, StoredGoalIsMovedIntoARangeWithoutZero) {
  ControllerConfig shifted = config_;
  shifted.mpc_limits.theta_min_rad = 0.2;
  ASSERT_EQ(controller_.configure(shifted), ConfigError::kOk);
  run(0.002);
  EXPECT_FLOAT_EQ(controller_.status().theta_goal_rad, 0.2f);
}

// Defect 3: a tick stamped 2 ms before the previous one made dt about 1.8e13 s; the PID integral blew up, both
// valves stayed at -1 for 3 s and the pressure fell from 40 to 0 kPa against 40 desired, with no fault.
TEST_F(JointControllerRegressionTest, ATickThatStepsBackDoesNotUpsetThePressureLoops) {
  arm_into(ControlMode::kDirectPressure);
  ASSERT_EQ(controller_.set_direct_pressures(30.0f, 30.0f, now_us_), CommandStatus::kAccepted);
  run(0.01);
  // Still filling, the valves not saturated: the integrator runs and the error is not zero at the glitch.
  ASSERT_GT(30.0 - plant_.p[0], 2.0);
  ASSERT_LT(last_.valve_command[0], 1.0f);
  tick_at(now_us_ - 2000);  // one glitched time stamp
  run(3.0);
  EXPECT_NEAR(plant_.p[0], 30.0, 1.0);
  EXPECT_NEAR(plant_.p[1], 30.0, 1.0);
  EXPECT_EQ(controller_.status().state, JointState::kClosedLoop);
}

TEST_F(JointControllerRegressionTest, AGlitchedTickIsRefusedAndCounted) {
  arm_into(ControlMode::kDirectPressure);
  ASSERT_EQ(controller_.set_direct_pressures(40.0f, 40.0f, now_us_), CommandStatus::kAccepted);
  run(1.0);
  const TickOutputs before = last_;
  const TickOutputs glitch = tick_at(now_us_ - 2000);
  // A refused tick repeats the last commands: nothing is integrated over a time that makes no sense.
  EXPECT_EQ(glitch.valve_command[0], before.valve_command[0]);
  EXPECT_EQ(glitch.valve_command[1], before.valve_command[1]);
  EXPECT_EQ(controller_.status().refused_ticks, 1u);
  EXPECT_EQ(controller_.status().state, JointState::kClosedLoop);  // one refused tick is no fault yet
  // The same time stamp again (dt = 0): the second refused tick among three latches the clock fault and vents.
  EXPECT_TRUE(venting(tick_at(now_us_)));
  EXPECT_EQ(controller_.status().refused_ticks, 2u);
  EXPECT_EQ(controller_.status().state, JointState::kFault);
  EXPECT_TRUE(controller_.status().latched_faults & kFaultClock);
}

TEST_F(JointControllerRegressionTest, ASingleGlitchIsForgiven) {
  arm_into(ControlMode::kDirectPressure);
  ASSERT_EQ(controller_.set_direct_pressures(40.0f, 40.0f, now_us_), CommandStatus::kAccepted);
  run(1.0);
  tick_at(now_us_ - 2000);
  run(0.01);
  tick_at(now_us_ + 20000);  // a jump forward (beyond the filter's 5 ms step): refused, time goes on from there
  now_us_ += 20000;
  run(0.01);
  EXPECT_EQ(controller_.status().refused_ticks, 2u);
  EXPECT_EQ(controller_.status().state, JointState::kClosedLoop);
  EXPECT_EQ(controller_.status().latched_faults, 0);
}

TEST_F(JointControllerRegressionTest, APersistentStepBackLatchesAndVentsWithinTwoTicks) {
  arm_into(ControlMode::kDirectPressure);
  ASSERT_EQ(controller_.set_direct_pressures(40.0f, 40.0f, now_us_), CommandStatus::kAccepted);
  run(1.0);
  now_us_ -= 500000;  // the clock steps back half a second and runs on from there
  int ticks = 0;
  for (; ticks < 5; ++ticks) {
    now_us_ += 1000;
    if (venting(tick_at(now_us_))) break;
  }
  EXPECT_LE(ticks, 1);  // the first bad tick is refused, the second latches and vents
  EXPECT_TRUE(controller_.status().latched_faults & kFaultClock);
  // The clock runs steadily again: the fault can be reset (the operator and the sensors are there).
  run(0.01);
  EXPECT_EQ(controller_.reset_faults(now_us_), CommandStatus::kAccepted);
  run(0.01);
  EXPECT_EQ(controller_.status().state, JointState::kIdle);
}

TEST_F(JointControllerRegressionTest, JumpsEveryTickLatchOnTheTenth) {
  arm_into(ControlMode::kDirectPressure);
  run(0.5);
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(controller_.status().latched_faults, 0) << "jump " << k;
    now_us_ += 20000;  // 20 ms between ticks, every tick
    controller_.operator_alive(now_us_);
    tick_at(now_us_);
  }
  EXPECT_TRUE(venting(last_));
  EXPECT_TRUE(controller_.status().latched_faults & kFaultClock);
  EXPECT_EQ(controller_.status().refused_ticks, 10u);
}

TEST_F(JointControllerRegressionTest, LateTicksBetweenGoodOnesDoNotLatch) {
  arm_into(ControlMode::kDirectPressure);
  run(0.5);
  for (int k = 0; k < 20; ++k) {
    now_us_ += 30000;  // a stalled loop: a late tick, then on time again
    controller_.operator_alive(now_us_);
    tick_at(now_us_);
    run(0.002);
  }
  EXPECT_EQ(controller_.status().latched_faults, 0);
  EXPECT_EQ(controller_.status().refused_ticks, 20u);
}

}  // namespace
}  // namespace softjoint::joint
