// The short closed-loop test: the tuned controller against the nominal plant on two 30 deg steps (-30 -> 0 ->
// 30 deg, shortened holds), through the same runner as the experiments. Asserts the joint reaches each goal,
// latches no fault, and that two runs with the same seed give bit-identical logs.
//
// Seed 3, as before (the earlier filter lost the angle with seeds 1 and 7; the 7-state filter of issue 10 does
// not). What remains seed-dependent is the accelerometer's bias, which the estimate and so the held angle carry.

#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace softjoint::experiments
