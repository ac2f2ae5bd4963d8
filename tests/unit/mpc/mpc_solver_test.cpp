// Interface behaviour of the MPC solver: validation, statuses, hard constraints at every iteration cap, warm
// start, the fixed-memory promise.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "mpc_scenario.hpp"
#include "random_problems.hpp"
#include "reference_qp.hpp"
#include "softjoint/control/mpc/mpc_solver.hpp"

namespace softjoint::control::mpc {
namespace {

using mpc_test::Problem;

template <typename S>
Reference<S, 20> to_reference(const Problem& p) {
  Reference<S, 20> r;
  for (size_t k = 0; k < r.size(); ++k) {
    r[k] = StageReference<S>{static_cast<S>(p.reference[k].theta_goal_rad),
                             static_cast<S>(p.reference[k].pressure_target0_kPa),
                             static_cast<S>(p.reference[k].pressure_target1_kPa)};
  }
  return r;
}

TEST(MpcConfig, RejectsBadInputsWithAReason) {
  const auto m = mpc_test::scenario_model(1.0 / 300.0);
  MpcWeights w;
  MpcLimits l;
  MpcSettings s;
  EXPECT_EQ(validate(m, w, l, s), ConfigStatus::kOk);
  MpcWeights bad_w = w;
  bad_w.pressure_per_kPa2 = -1.0;
  EXPECT_EQ(validate(m, bad_w, l, s), ConfigStatus::kNegativeWeight);
  MpcWeights zero_w;
  zero_w.angle_per_rad2 = zero_w.velocity_per_rad2_s2 = zero_w.pressure_per_kPa2 = 0.0;
  EXPECT_EQ(validate(m, zero_w, l, s), ConfigStatus::kAllWeightsZero);
  MpcLimits bad_l = l;
  bad_l.theta_min_rad = 1.0;
  bad_l.theta_max_rad = 0.5;
  EXPECT_EQ(validate(m, w, bad_l, s), ConfigStatus::kBadAngleLimits);
  bad_l = l;
  bad_l.pressure_max_kPa = bad_l.pressure_min_kPa;
  EXPECT_EQ(validate(m, w, bad_l, s), ConfigStatus::kBadPressureLimits);
  bad_l = l;
  bad_l.pressure_step_max_kPa = 0.0;
  EXPECT_EQ(validate(m, w, bad_l, s), ConfigStatus::kBadPressureStep);
  MpcSettings bad_s = s;
  bad_s.max_iterations = 0;
  EXPECT_EQ(validate(m, w, l, bad_s), ConfigStatus::kBadSettings);
  auto bad_m = m;
  bad_m.Ad(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(validate(bad_m, w, l, s), ConfigStatus::kNonFiniteModel);
  bad_m = m;
  bad_m.dt_s = 0.0;
  EXPECT_EQ(validate(bad_m, w, l, s), ConfigStatus::kBadModelStep);
  EXPECT_STRNE(to_string(ConfigStatus::kBadPressureStep), to_string(ConfigStatus::kOk));
  EXPECT_STRNE(to_string(SolveStatus::kSolved), to_string(SolveStatus::kIterationCap));

  MpcSolver<float, 20> solver;
  EXPECT_EQ(solver.configure(m, w, bad_l, s), ConfigStatus::kBadPressureStep);
  EXPECT_FALSE(solver.configured());
}

TEST(MpcSolve, UnconfiguredAndNonFiniteInputsHoldThePreviousInputInsideTheBox) {
  MpcSolver<float, 20> solver;
  const auto ref = constant_reference<float, 20>(0.5f, 90.0f, 60.0f);
  model::StateVector<float> x(0.0f, 0.0f, 50.0f, 50.0f);
  const auto& a = solver.solve(x, model::InputVector<float>(40.0f, 45.0f), ref);
  EXPECT_EQ(a.status, SolveStatus::kNotConfigured);
  EXPECT_FLOAT_EQ(a.first_input(0), 40.0f);
  EXPECT_FLOAT_EQ(a.first_input(1), 45.0f);

  ASSERT_EQ(solver.configure(mpc_test::scenario_model(1.0 / 300.0), MpcWeights{}, MpcLimits{}, MpcSettings{}),
            ConfigStatus::kOk);
  x(1) = std::numeric_limits<float>::quiet_NaN();
  const auto& b = solver.solve(x, model::InputVector<float>(200.0f, 45.0f), ref);
  EXPECT_EQ(b.status, SolveStatus::kNumericalTrouble);
  EXPECT_FLOAT_EQ(b.first_input(0), 137.9f);  // held, then projected into the box
  EXPECT_FLOAT_EQ(b.first_input(1), 45.0f);
}

TEST(MpcSolve, SteadyStateAtTheTargetsNeedsNoConstraintAndStaysThere) {
  MpcSolver<double, 20> solver;
  ASSERT_EQ(solver.configure(mpc_test::scenario_model(1.0 / 300.0), MpcWeights{}, MpcLimits{}, MpcSettings{}),
            ConfigStatus::kOk);
  const auto t = mpc_test::pressure_targets(0.5, 90.0);
  const model::StateVector<double> x(0.0, t.theta_goal_rad, t.pressure_target0_kPa, t.pressure_target1_kPa);
  const auto& sol = solver.solve(x, model::InputVector<double>(t.pressure_target0_kPa, t.pressure_target1_kPa),
                                 constant_reference<double, 20>(t.theta_goal_rad, t.pressure_target0_kPa,
                                                                t.pressure_target1_kPa));
  EXPECT_EQ(sol.status, SolveStatus::kSolved);
  EXPECT_NEAR(sol.first_input(0), t.pressure_target0_kPa, 1e-6);
  EXPECT_NEAR(sol.first_input(1), t.pressure_target1_kPa, 1e-6);
  EXPECT_NEAR(sol.objective, 0.0, 1e-9);
  EXPECT_NEAR(sol.states(1, 20), t.theta_goal_rad, 1e-9);
}

TEST(MpcSolve, PredictedTrajectoryIsTheModelUnderTheReturnedInputs) {
  const auto m = mpc_test::scenario_model(1.0 / 300.0);
  MpcSolver<double, 20> solver;
  ASSERT_EQ(solver.configure(m, MpcWeights{}, MpcLimits{}, MpcSettings{}), ConfigStatus::kOk);
  const model::StateVector<double> x(0.3, -0.2, 40.0, 80.0);
  const auto& sol = solver.solve(x, model::InputVector<double>(40.0, 80.0),
                                 constant_reference<double, 20>(0.8, 90.0, 37.0));
  EXPECT_TRUE((sol.states.col(0) - x).isZero(0.0));
  for (int k = 0; k < 20; ++k) {
    EXPECT_TRUE((sol.states.col(k + 1) - m.step(sol.states.col(k), sol.inputs.col(k))).isZero(1e-9));
  }
  // Towards +0.8 rad: bladder 0 up, bladder 1 down.
  EXPECT_GT(sol.first_input(0), 40.0);
  EXPECT_LT(sol.first_input(1), 80.0);
}

// The hard constraints hold for the returned inputs at every cap from 1 up, for previous inputs inside and far
// outside the box (the box wins then; the rate is measured from the clamped previous input).
TEST(MpcSolve, HardConstraintsHoldAtEveryIterationCap) {
  std::mt19937 rng(7);
  for (int instance = 0; instance < 30; ++instance) {
    Problem p = mpc_test::random_problem(rng, 1.0 / 300.0, 20);
    if (instance % 3 == 0) p.previous_input << -50.0, 400.0;  // far outside, more than one step
    for (int cap = 1; cap <= 40; cap += (cap < 10 ? 1 : 7)) {
      MpcSettings s;
      s.max_iterations = cap;
      MpcSolver<float, 20> solver;
      ASSERT_EQ(solver.configure(p.model, p.weights, p.limits, s), ConfigStatus::kOk);
      const auto& sol = solver.solve(p.x0.cast<float>(), p.previous_input.cast<float>(), to_reference<float>(p));
      ASSERT_NE(sol.status, SolveStatus::kNumericalTrouble);
      EXPECT_LE(sol.iterations, cap);
      const Eigen::MatrixXd inputs = sol.inputs.cast<double>();
      // float rounding of P_D[k-1] +/- dP: a few ulp of 138 kPa.
      EXPECT_LE(mpc_test::hard_constraint_violation(p, inputs), 1e-4) << "instance " << instance << " cap " << cap;
      EXPECT_EQ(sol.previous_input_outside_box, instance % 3 == 0);
      if (instance % 3 == 0) {
        EXPECT_FLOAT_EQ(sol.first_input(0), static_cast<float>(p.limits.pressure_min_kPa));
        EXPECT_FLOAT_EQ(sol.first_input(1), static_cast<float>(p.limits.pressure_max_kPa));
      }
    }
  }
}

// The warm start shifts the active set by one stage and repeats the last stage, so a full set (2T rows) can
// come back with more than 2T rows marked active; the solver must cut it down and still reach the optimum.
// Repeated solves of random instances with many active rows (tight and impossible angle limits, rate limits)
// exercise that; the sanitizers catch any out-of-bounds index.
TEST(MpcSolve, WarmStartFromLargeActiveSetsMatchesAColdSolve) {
  std::mt19937 rng(77u);
  MpcSettings warm;
  warm.max_iterations = 2000;
  MpcSettings cold = warm;
  cold.warm_start = false;
  int compared = 0;
  int many_iterations = 0;
  for (int i = 0; i < 40; ++i) {
    const Problem p = mpc_test::random_problem(rng, 1.0 / 300.0, 20);
    MpcSolver<double, 20> a;
    MpcSolver<double, 20> b;
    ASSERT_EQ(a.configure(p.model, p.weights, p.limits, warm), ConfigStatus::kOk);
    ASSERT_EQ(b.configure(p.model, p.weights, p.limits, cold), ConfigStatus::kOk);
    const auto r = to_reference<double>(p);
    model::StateVector<double> x = p.x0;
    model::InputVector<double> u = p.previous_input;
    for (int k = 0; k < 3; ++k) {
      const auto& sa = a.solve(x, u, r);
      const auto& sb = b.solve(x, u, r);
      ASSERT_EQ(sb.status, SolveStatus::kSolved) << "instance " << i << " step " << k;
      ASSERT_EQ(sa.status, SolveStatus::kSolved) << "instance " << i << " step " << k;
      EXPECT_NEAR(sa.objective, sb.objective, 1e-7 * (1.0 + std::fabs(sb.objective))) << "instance " << i;
      many_iterations += sb.iterations >= 30;
      ++compared;
      u = sb.first_input;
      x = p.model.step(x, u);
    }
  }
  EXPECT_EQ(compared, 120);
  EXPECT_GT(many_iterations, 5);  // the instances do drive large active sets
}

TEST(MpcSolve, WarmStartGivesTheSameSolutionWithFewerIterations) {
  const auto m = mpc_test::scenario_model(1.0 / 300.0);
  MpcSettings warm;
  warm.max_iterations = 2000;
  MpcSettings cold = warm;
  cold.warm_start = false;
  MpcSolver<double, 20> a;
  MpcSolver<double, 20> b;
  ASSERT_EQ(a.configure(m, MpcWeights{}, MpcLimits{}, warm), ConfigStatus::kOk);
  ASSERT_EQ(b.configure(m, MpcWeights{}, MpcLimits{}, cold), ConfigStatus::kOk);
  const auto t = mpc_test::pressure_targets(1.0, 90.0);
  const auto ref = constant_reference<double, 20>(t.theta_goal_rad, t.pressure_target0_kPa, t.pressure_target1_kPa);
  model::StateVector<double> x(0.0, 0.0, 90.0, 90.0);
  model::InputVector<double> u(90.0, 90.0);
  int warm_iterations = 0;
  int cold_iterations = 0;
  for (int k = 0; k < 60; ++k) {
    const auto& sa = a.solve(x, u, ref);
    const auto& sb = b.solve(x, u, ref);
    ASSERT_EQ(sa.status, SolveStatus::kSolved);
    ASSERT_EQ(sb.status, SolveStatus::kSolved);
    EXPECT_NEAR(sa.objective, sb.objective, 1e-7 * (1.0 + sb.objective));
    warm_iterations += sa.iterations;
    cold_iterations += sb.iterations;
    u = sa.first_input;
    x = m.step(x, u);
  }
  EXPECT_LT(warm_iterations, cold_iterations / 2);
}

TEST(MpcSolve, DoesNotAllocate) {
  MpcSolver<float, 20> solver;
  ASSERT_EQ(solver.configure(mpc_test::scenario_model(1e-3), MpcWeights{}, MpcLimits{}, MpcSettings{}),
            ConfigStatus::kOk);
  const auto ref = constant_reference<float, 20>(-0.7f, 43.0f, 90.0f);
  Eigen::internal::set_is_malloc_allowed(false);
  const auto& sol = solver.solve(model::StateVector<float>(0.0f, 0.4f, 80.0f, 50.0f),
                                 model::InputVector<float>(80.0f, 50.0f), ref);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_NE(sol.status, SolveStatus::kNumericalTrouble);
  EXPECT_LT(sol.first_input(0), 80.0f);  // towards negative theta: bladder 0 deflates
}

}  // namespace
}  // namespace softjoint::control::mpc
