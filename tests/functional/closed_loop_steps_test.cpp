// The short closed-loop test: the tuned controller against the nominal plant on two 30 deg steps (-30 -> 0 ->
// 30 deg, shortened holds), through the same runner as the experiments. Asserts the joint reaches each goal,
// latches no fault, and that two runs with the same seed give bit-identical logs.
//
// Seed 3, as before (the earlier filter lost the angle with seeds 1 and 7; the 7-state filter of issue 10 does
// not). What remains seed-dependent is the accelerometer's bias, which the estimate and so the held angle carry.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "controller_config_file.hpp"
#include "plant_params.hpp"
#include "runner.hpp"
#include "scenarios.hpp"

namespace softjoint::experiments {
namespace {

using closed_loop::kDeg_rad;

RunContext context() {
  RunContext ctx;
  ctx.plant_file = sim::nominal_plant_params_path();
  ctx.seed = 3;
  std::string error;
  EXPECT_TRUE(closed_loop::load_controller_config(closed_loop::controller_params_path("controller_tuned.ini"), {},
                                                  &ctx.controller, &error))
      << error;
  return ctx;
}

closed_loop::Scenario short_steps() {
  closed_loop::StepSequence seq;
  seq.goals_rad = {-30.0 * kDeg_rad, 0.0, 30.0 * kDeg_rad};
  seq.initial_hold_s = 1.5;
  seq.hold_s = 2.5;
  return closed_loop::step_sequence_scenario("short_steps", 2, seq);
}

TEST(ClosedLoopSteps, ReachesTheGoalsWithoutFaultsAndIsDeterministic) {
  const RunContext ctx = context();
  closed_loop::RunLog a, b;
  std::string error;
  ASSERT_TRUE(run_scenario(ctx, ctx.controller, short_steps(), &a, &error)) << error;
  // The log stays behind for a look when an assertion below fails.
  const std::string csv = ::testing::TempDir() + "/closed_loop_steps.csv";
  EXPECT_TRUE(closed_loop::write_log_csv(a, csv, 1, &error)) << error;
  EXPECT_TRUE(a.refusals.empty());
  EXPECT_EQ(faults_seen(a), 0);
  // At the end of each hold (mean over its last 0.3 s) the joint is within the bound of its goal. Offset-free
  // action removes the model's error; what is left is the estimate's (seed 3's accelerometer bias) and the
  // short 2.5 s holds: measured -0.01, -0.42 and -0.71 deg, so 1 deg (it was 6 deg without offset-free action).
  const double bound_rad = 1.0 * kDeg_rad;
  const double ends_s[] = {0.1 + 1.5, 0.1 + 4.0, 0.1 + 6.5};
  const double goals_rad[] = {-30.0 * kDeg_rad, 0.0, 30.0 * kDeg_rad};
  for (int i = 0; i < 3; ++i) {
    double sum = 0.0;
    int n = 0;
    for (const auto& r : a.rows) {
      if (r.t_s > ends_s[i] - 0.3 && r.t_s <= ends_s[i] - 0.001) {
        sum += r.theta_rad;
        ++n;
      }
    }
    ASSERT_GT(n, 0);
    EXPECT_NEAR(sum / n, goals_rad[i], bound_rad) << "hold " << i;
  }
  // The joint runs in closed loop (state kClosedLoop = 3) from the mode command on.
  EXPECT_EQ(a.rows.back().state, 3);
  ASSERT_TRUE(run_scenario(ctx, ctx.controller, short_steps(), &b, &error)) << error;
  EXPECT_TRUE(closed_loop::logs_identical(a, b));
  // Another seed changes the sensor noise, so the logs differ: the comparison is not vacuous.
  RunContext other = ctx;
  other.seed = 8;
  closed_loop::RunLog c;
  ASSERT_TRUE(run_scenario(other, other.controller, short_steps(), &c, &error)) << error;
  EXPECT_FALSE(closed_loop::logs_identical(a, c));
}

// The Monte Carlo's worst plant (montecarlo seed 2, run 17): 17 ms of sensor latency, which the pressure loops see
// too, valves 13 % faster, bladders 14 % smaller, 25 % less damping. Without the pressure derivative (pid.kd) the
// PI loops and the MPC lock into a 7 Hz limit cycle, valves banging (measured: 15.3 deg peak to peak in the last
// second of the first hold); with it 1.35 deg, the end of the step's settling. The bound sits between the two.
double hold_peak_to_peak_deg(const joint::ControllerConfig& config) {
  RunContext ctx = context();
  sim::PlantParams nominal;
  std::string error;
  EXPECT_TRUE(sim::load_plant_params(ctx.plant_file, &nominal, &error)) << error;
  // The Monte Carlo's run exactly (its fig7 steps, its seed), up to the end of the first 30 deg hold.
  closed_loop::Scenario sc;
  EXPECT_TRUE(closed_loop::builtin_scenario("fig7", static_cast<uint8_t>(joint::ControlMode::kPositionStiffnessMpc), &sc));
  sc.duration_s = 2.6;
  while (!sc.operator_events.empty() && sc.operator_events.back().at_us > closed_loop::to_us(sc.duration_s)) {
    sc.operator_events.pop_back();
  }
  sc.seed = 2017;
  sc.sensor_delay_ticks = 17;
  auto scaled = [&sc](const char* key, double value) {
    char text[128];
    std::snprintf(text, sizeof text, "%s=%.17g", key, value);  // conductances are ~1e-9: no fixed point
    sc.plant_overrides.push_back(text);
  };
  scaled("inertia_kg_m2", nominal.inertia_kg_m2 * 1.1129);
  scaled("damping_Nm_s_per_rad", nominal.damping_Nm_s_per_rad * 0.7483);
  scaled("valve_conductance_m3_per_s_Pa", nominal.valve_conductance_m3_per_s_Pa * 1.1299);
  scaled("bladder_volume_m3", nominal.bladder_volume_m3 * 0.8568);
  scaled("hysteresis_torque_Nm", nominal.hysteresis_torque_Nm * 0.7254);
  scaled("hysteresis_pressure_coeff_Nm_per_Pa", nominal.hysteresis_pressure_coeff_Nm_per_Pa * 0.7254);
  closed_loop::RunLog log;
  EXPECT_TRUE(run_scenario(ctx, config, sc, &log, &error, /*keep_seed=*/true)) << error;
  EXPECT_EQ(faults_seen(log), 0);
  // The last second of the 30 deg hold (2.6 s ends it).
  double lo = 1e9, hi = -1e9;
  for (const auto& r : log.rows) {
    if (r.t_s > 1.6 && r.t_s <= 2.6) {
      lo = std::fmin(lo, r.theta_rad);
      hi = std::fmax(hi, r.theta_rad);
    }
  }
  EXPECT_LT(lo, hi);
  return (hi - lo) / kDeg_rad;
}

TEST(ClosedLoopSteps, HoldsWithoutALimitCycleAtSeventeenMillisecondsOfLatency) {
  const joint::ControllerConfig shipped = context().controller;
  ASSERT_GT(shipped.pid.kd_s_per_kPa, 0.0f);
  EXPECT_LT(hold_peak_to_peak_deg(shipped), 4.0);
  joint::ControllerConfig without_derivative = shipped;
  without_derivative.pid.kd_s_per_kPa = 0.0f;
  EXPECT_GT(hold_peak_to_peak_deg(without_derivative), 4.0);  // the check can fail
}

}  // namespace
}  // namespace softjoint::experiments
