#include "scenario.hpp"

#include <gtest/gtest.h>

#include "scenarios.hpp"
#include "sensor_inputs.hpp"
#include "softjoint/joint/joint_state.hpp"

namespace softjoint::closed_loop {
namespace {

TEST(Scenario, EventsStaySortedAndStableForEqualTimes) {
  Scenario s;
  s.duration_s = 1.0;
  add_operator_event(&s, setpoint_at(0.5, 0.1, 50.0));
  add_operator_event(&s, arm_at(0.2));
  add_operator_event(&s, setpoint_at(0.5, 0.2, 50.0));
  ASSERT_EQ(s.operator_events.size(), 3u);
  EXPECT_EQ(s.operator_events[0].action, OperatorAction::kArm);
  EXPECT_FLOAT_EQ(s.operator_events[1].theta_goal_rad, 0.1f);
  EXPECT_FLOAT_EQ(s.operator_events[2].theta_goal_rad, 0.2f);
  add_plant_event(&s, torque_at(0.9, 1.0));
  add_plant_event(&s, torque_at(0.3, 2.0));
  EXPECT_EQ(s.plant_events[0].torque_Nm, 2.0);
  std::string error;
  EXPECT_TRUE(validate_scenario(s, &error)) << error;
}

TEST(Scenario, ValidationNamesTheProblem) {
  Scenario s;
  std::string error;
  EXPECT_FALSE(validate_scenario(s, &error));  // no duration
  s.duration_s = 1.0;
  s.operator_events.push_back(arm_at(2.0));
  EXPECT_FALSE(validate_scenario(s, &error));
  EXPECT_NE(error.find("after the end"), std::string::npos);
  s.operator_events = {mode_at(0.5, 9)};
  EXPECT_FALSE(validate_scenario(s, &error));
  EXPECT_NE(error.find("mode 9"), std::string::npos);
  s.operator_events = {arm_at(0.6), arm_at(0.5)};  // pushed by hand, out of order
  EXPECT_FALSE(validate_scenario(s, &error));
  EXPECT_NE(error.find("out of time order"), std::string::npos);
  s.operator_events.clear();
  sim::FaultEvent bad;
  bad.duration_s = -1.0;
  s.plant_events = {fault_at(0.1, bad)};
  EXPECT_FALSE(validate_scenario(s, &error));
}

TEST(Scenario, MicrosecondsRoundToNearest) {
  EXPECT_EQ(to_us(0.0), 0u);
  EXPECT_EQ(to_us(-1.0), 0u);
  EXPECT_EQ(to_us(0.1), 100000u);
  EXPECT_EQ(to_us(1.0000004), 1000000u);
  EXPECT_EQ(to_us(1.0000006), 1000001u);
}

TEST(Scenarios, Table1IsThePapersSequence) {
  Scenario s;
  ASSERT_TRUE(builtin_scenario("table1", 2, &s));
  std::vector<double> goals_deg;
  for (const auto& e : s.operator_events) {
    if (e.action == OperatorAction::kSetSetpoint) goals_deg.push_back(static_cast<double>(e.theta_goal_rad) / kDeg_rad);
  }
  const std::vector<double> expected = {-60, -30, 0, 30, 60, 30, 0, -30, -60};
  ASSERT_EQ(goals_deg.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_NEAR(goals_deg[i], expected[i], 1e-4);
  EXPECT_NEAR(s.duration_s, 0.1 + 5.0 + 8 * 10.0, 1e-9);
  EXPECT_NEAR(first_step_time_s(table1_sequence()), 5.1, 1e-12);
  EXPECT_EQ(s.operator_events[0].action, OperatorAction::kArm);
  EXPECT_EQ(s.operator_events[1].mode, 2);
}

TEST(Scenarios, StreamsFollowTheirSines) {
  Scenario s;
  ASSERT_TRUE(builtin_scenario("fig6", 2, &s));
  double lo = 1e9, hi = -1e9;
  for (const auto& e : s.operator_events) {
    if (e.action != OperatorAction::kSetSetpoint) continue;
    lo = std::min(lo, static_cast<double>(e.stiffness_pressure_kPa));
    hi = std::max(hi, static_cast<double>(e.stiffness_pressure_kPa));
    EXPECT_EQ(e.theta_goal_rad, 0.0f);
  }
  EXPECT_NEAR(lo, 5.0 * kPsi_kPa, 0.01);
  EXPECT_NEAR(hi, 15.0 * kPsi_kPa, 0.01);
  // fig7: a step every 2.5 s between +30 and -30 deg.
  ASSERT_TRUE(builtin_scenario("fig7", 2, &s));
  int changes = 0;
  float last = 0.0f;
  for (const auto& e : s.operator_events) {
    if (e.action != OperatorAction::kSetSetpoint) continue;
    if (e.theta_goal_rad != last) ++changes;
    last = e.theta_goal_rad;
    EXPECT_NEAR(std::fabs(static_cast<double>(e.theta_goal_rad)), 30.0 * kDeg_rad, 1e-6);
  }
  EXPECT_EQ(changes, 13);  // the first goal (from 0), then a step every 2.5 s over 30 s
  std::string error;
  for (const std::string& name : builtin_scenario_names()) {
    ASSERT_TRUE(builtin_scenario(name, 2, &s)) << name;
    EXPECT_TRUE(validate_scenario(s, &error)) << name << ": " << error;
  }
  EXPECT_FALSE(builtin_scenario("nope", 2, &s));
}

TEST(Scenarios, SineTrackingStartsAtZeroThenFollowsTheSine) {
  const Scenario s = sine_tracking_scenario("t", 2, 0.3, 0.5, 60.0, 1.0, 5.0);
  for (const auto& e : s.operator_events) {
    if (e.action != OperatorAction::kSetSetpoint) continue;
    const double t = static_cast<double>(e.at_us) * 1e-6;
    const double expected = t < 1.1 ? 0.0 : 0.3 * std::sin(2.0 * 3.14159265358979 * 0.5 * (t - 1.1));
    EXPECT_NEAR(static_cast<double>(e.theta_goal_rad), expected, 1e-5);
  }
}

TEST(SensorInputs, FreshOnlyWhenEveryChannelIsValid) {
  sim::PlantSensors s;
  s.pressure_kPa = {12.5f, 30.0f};
  s.imu.gyro_z_rad_per_s = 0.25f;
  s.pressure_valid = {true, true};
  s.gyro_valid = true;
  s.accel_valid = true;
  joint::TickInputs in = make_tick_inputs(s, 4000);
  EXPECT_EQ(in.now_us, 4000u);
  EXPECT_TRUE(in.pressure_fresh);
  EXPECT_TRUE(in.imu_fresh);
  EXPECT_EQ(in.pressure_kPa[1], 30.0f);
  EXPECT_EQ(in.imu.gyro_z_rad_per_s, 0.25f);
  s.pressure_valid = {true, false};
  s.accel_valid = false;
  in = make_tick_inputs(s, 5000);
  EXPECT_FALSE(in.pressure_fresh);
  EXPECT_FALSE(in.imu_fresh);
  s.pressure_valid = {false, true};
  s.accel_valid = true;
  s.gyro_valid = false;
  in = make_tick_inputs(s, 5000);
  EXPECT_FALSE(in.pressure_fresh);
  EXPECT_FALSE(in.imu_fresh);
}

}  // namespace
}  // namespace softjoint::closed_loop
