// The MPC's start state predicted over the sensor latency (ControllerConfig::sensor_latency_ticks): against a
// plant whose samples reach the controller late, the prediction must take out what the delay puts in.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>

#include "linear_test_plant.hpp"
#include "softjoint/joint/joint_controller.hpp"

namespace softjoint::joint {
namespace {

using test::LinearTestPlant;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;

struct StepResult {
  double overshoot_rad = 0.0;       // beyond the goal, after it was first reached
  double last_second_pp_rad = 0.0;  // peak to peak of the angle in the last second (a hold that rings)
  double end_error_rad = 0.0;
};

// A 30 deg step with the samples delay_ticks old when they reach the controller.
StepResult delayed_step(int delay_ticks, int compensated_ticks) {
  ControllerConfig config;
  // The configuration this test was written against (the structs' own defaults before ControllerConfig{} became
  // the shipped one): the round-number model, no input-rate weight, 8 kPa steps, the filter's plain gates. The
  // shipped tuning already damps this plant's step; here the latency prediction alone works against the ringing.
  config.joint = model::JointParams{};
  config.mpc_weights.input_rate_per_kPa2 = 0.0;
  config.mpc_limits.pressure_step_max_kPa = 8.0;
  config.filter.gates.accel_norm_tolerance_m_per_s2 = 3.0f;
  config.filter.initial_bias_sigma_rad_per_s = 0.1f;
  config.filter.disturbance_walk_rad_per_sqrt_s = 0.02f;
  config.filter.angle_walk_rad_per_sqrt_s = 0.0f;
  config.filter.gyro_innovation_gate_chi2 = 0.0f;
  config.filter.initial_accel_bias_sigma_m_per_s2 = 0.2f;
  config.stiffness_curve = control::StiffnessCurve{};
  config.joint.stiffness_Nm_per_rad = 25.0;
  config.sensor_latency_ticks = compensated_ticks;
  JointController controller;
  EXPECT_EQ(controller.configure(config), ConfigError::kOk);
  LinearTestPlant plant;
  plant.joint = config.joint;
  std::deque<TickInputs> line;
  uint64_t now_us = 1000000;
  TickOutputs out;
  const double goal = 30.0 * kDegToRad;
  StepResult r;
  double lo = 1e9, hi = -1e9;
  bool reached = false;
  const int ticks = 4000;
  for (int k = 0; k < ticks; ++k) {
    now_us += 1000;
    if (k == 20) {
      EXPECT_EQ(controller.arm(now_us), CommandStatus::kAccepted);
      EXPECT_EQ(controller.set_mode(static_cast<uint8_t>(ControlMode::kPositionStiffnessMpc), now_us),
                CommandStatus::kAccepted);
      EXPECT_EQ(controller.set_setpoint(static_cast<float>(goal), 40.0f, now_us), CommandStatus::kAccepted);
    }
    if (now_us % 100000 == 0) controller.operator_alive(now_us);
    line.push_back(plant.sense(now_us));
    TickInputs in = line.front();
    if (static_cast<int>(line.size()) > delay_ticks) line.pop_front();
    in.now_us = now_us;
    out = controller.tick(in);
    plant.step(out.valve_command, 1e-3);
    if (k > 20) {
      if (std::fabs(plant.theta - goal) < 1.0 * kDegToRad) reached = true;
      if (reached) r.overshoot_rad = std::max(r.overshoot_rad, plant.theta - goal);
      if (k >= ticks - 1000) {
        lo = std::min(lo, plant.theta);
        hi = std::max(hi, plant.theta);
      }
    }
  }
  EXPECT_EQ(controller.status().latched_faults, 0);
  EXPECT_TRUE(reached);
  r.last_second_pp_rad = hi - lo;
  r.end_error_rad = plant.theta - goal;
  return r;
}

TEST(LatencyCompensation, PredictingOverTheLatencyDampsTheStep) {
  for (int delay : {8, 15}) {
    const StepResult plain = delayed_step(delay, 0);
    const StepResult predicted = delayed_step(delay, delay);
    // Measured: delay 8: overshoot 4.37 -> 0.90 deg, last second 4.28 -> 0.86 deg pp; delay 15: 7.41 -> 1.90
    // deg, 17.5 -> 2.27 deg pp (without the prediction the hold is a limit cycle).
    EXPECT_LT(predicted.overshoot_rad, 0.5 * plain.overshoot_rad) << delay;
    EXPECT_LT(predicted.last_second_pp_rad, 0.3 * plain.last_second_pp_rad) << delay;
    EXPECT_LT(predicted.last_second_pp_rad, 2.5 * kDegToRad) << delay;
  }
}

TEST(LatencyCompensation, WithoutLatencyNothingIsPredicted) {
  // Samples on time and no latency configured: the step is the controller's own (no prediction step is taken).
  const StepResult r = delayed_step(0, 0);
  EXPECT_LT(r.last_second_pp_rad, 0.5 * kDegToRad);
  EXPECT_LT(std::fabs(r.end_error_rad), 0.5 * kDegToRad);
}

TEST(LatencyCompensation, LatencyBeyondTheBufferIsRefused) {
  JointController controller;
  ControllerConfig config;
  config.sensor_latency_ticks = kMaxLatencyTicks + 1;
  EXPECT_EQ(controller.configure(config), ConfigError::kTiming);
  config.sensor_latency_ticks = -1;
  EXPECT_EQ(controller.configure(config), ConfigError::kTiming);
  config.sensor_latency_ticks = kMaxLatencyTicks;
  EXPECT_EQ(controller.configure(config), ConfigError::kOk);
}

}  // namespace
}  // namespace softjoint::joint
