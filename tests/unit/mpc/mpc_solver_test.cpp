// Interface behaviour of the MPC solver: validation, statuses, hard constraints at every iteration cap, warm
// start, the fixed-memory promise.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "mpc_scenario.hpp"
#include "random_problems.hpp"
#include "reference_qp.hpp"
#include "softjoint/control/mpc/mpc_solver_impl.hpp"
#include "softjoint/joint/controller_config.hpp"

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
  bad_s = s;
  bad_s.work_budget = kMinimumWorkBudget - 1;  // too small to finish a solve of the empty set
  EXPECT_EQ(validate(m, w, l, bad_s), ConfigStatus::kBadSettings);
  bad_s.work_budget = 0;  // no budget
  EXPECT_EQ(validate(m, w, l, bad_s), ConfigStatus::kOk);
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
  warm.work_budget = 0;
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
  warm.work_budget = 0;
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

// Sequential clamping onto the hard constraints (as the solver projects its plans), in double.
Eigen::MatrixXd projected(const Problem& p, Eigen::MatrixXd u) {
  const double dp = p.limits.pressure_step_max_kPa;
  model::InputVector<double> last = p.previous_input;
  for (int i = 0; i < 2; ++i) {
    last(i) = std::clamp(last(i), p.limits.pressure_min_kPa - dp, p.limits.pressure_max_kPa + dp);
  }
  for (int k = 0; k < p.horizon; ++k) {
    for (int i = 0; i < 2; ++i) {
      const double lo = std::max(p.limits.pressure_min_kPa, last(i) - dp);
      const double hi = std::min(p.limits.pressure_max_kPa, last(i) + dp);
      u(i, k) = std::clamp(u(i, k), lo, hi);
      last(i) = u(i, k);
    }
  }
  return u;
}

// The work budget (issue 11): whatever the state, goal, limits and active set, a solve charges at most its
// budget, returns inputs within the hard constraints, and when the budget ends it early, the plan is the better
// of its iterate and the previous plan shifted by one stage (never worse than the shifted plan). Random
// instances, cold and then warm along their own closed loop, at the smallest accepted budget, a middle one and
// the default (float32 throughout, the firmware's solver).
TEST(MpcBudget, EverySolveStaysWithinItsBudgetAndAnEarlyEndKeepsTheBestFeasiblePlan) {
  std::mt19937 rng(11u);
  int exhausted = 0;
  int used_previous = 0;
  int compared_with_previous = 0;
  for (const int budget : {kMinimumWorkBudget, 150000, kDefaultWorkBudget}) {
    for (int instance = 0; instance < 40; ++instance) {
      Problem p = mpc_test::random_problem(rng, 1.0 / 300.0, 20);
      MpcSettings s;
      s.max_iterations = 1000;  // the budget, not the cap, ends these solves
      s.work_budget = budget;
      MpcSolver<float, 20, float> solver;
      ASSERT_EQ(solver.configure(p.model, p.weights, p.limits, s), ConfigStatus::kOk);
      const auto r = to_reference<float>(p);
      Eigen::Matrix<double, 2, 20> previous_plan;  // fixed size: GCC 12 -O2 misreads a resized MatrixXd's block copy
      for (int k = 0; k < 4; ++k) {
        const auto& sol = solver.solve(p.x0.cast<float>(), p.previous_input.cast<float>(), r);
        ASSERT_NE(sol.status, SolveStatus::kNumericalTrouble) << "instance " << instance;
        EXPECT_LE(sol.work, budget) << "instance " << instance << " solve " << k;
        EXPECT_GT(sol.work, 0);
        const Eigen::MatrixXd inputs = sol.inputs.cast<double>();
        EXPECT_LE(mpc_test::hard_constraint_violation(p, inputs), 1e-4) << "instance " << instance;
        EXPECT_EQ(sol.budget_exhausted, sol.status == SolveStatus::kIterationCap) << "instance " << instance;
        if (sol.budget_exhausted) {
          ++exhausted;
          used_previous += sol.used_previous_plan;
          if (k > 0) {
            // The previous plan shifted by one stage, the last stage repeated, projected for this step.
            Eigen::Matrix<double, 2, 20> shifted;
            shifted.leftCols(19) = previous_plan.rightCols(19);
            shifted.col(19) = previous_plan.col(19);
            const double shifted_cost = mpc_test::evaluate_cost(p, projected(p, shifted));
            EXPECT_LE(mpc_test::evaluate_cost(p, inputs), shifted_cost * (1.0 + 1e-5) + 1e-6)
                << "instance " << instance << " solve " << k;
            ++compared_with_previous;
          }
        } else {
          EXPECT_FALSE(sol.used_previous_plan);
        }
        previous_plan = inputs;
        p.previous_input = sol.first_input.cast<double>();
        p.x0 = p.model.step(p.x0, p.previous_input);
      }
    }
  }
  std::printf("budget exhausted in %d solves (previous plan used in %d), %d compared with the shifted plan\n",
              exhausted, used_previous, compared_with_previous);
  EXPECT_GT(exhausted, 50);           // the instances do run into the budget
  EXPECT_GT(compared_with_previous, 20);
  EXPECT_GT(used_previous, 0);        // both candidates win sometimes
  EXPECT_LT(used_previous, exhausted);
}

// A warm set too large to be solved and reduced within one budget must shrink, not be shifted on unsolved for
// ever: with all 40 box rows active (a goal beyond reach) and then a goal on the other side (every multiplier
// changes sign), table1 measured the joint held at its old plan for the rest of the run, every solve out of
// budget. The identified model of controller_tuned.ini (unity pressure gain), its weights and rate limit, the
// default budget, float32 throughout.
TEST(MpcBudget, AWarmSetTooLargeForOneBudgetShrinksInsteadOfStalling) {
  const double dt = 1.0 / 300.0;
  model::JointParams jp = joint::ControllerConfig{}.joint;  // the identified model (the parameter table's)
  jp.alpha1_rad = 0.0;
  jp.pressure_gain_per_s = jp.pressure_pole_per_s;  // unity pressure gain, as the controller runs it
  model::DiscreteModel<double> m;
  ASSERT_EQ(model::discretize(model::continuous_model(jp, model::ModelStructure::kEquilibriumPlane), dt,
                              model::Discretization::kTustin, &m),
            model::DiscretizeStatus::kOk);
  const model::DiscreteModel<float> plant = m.cast<float>();
  MpcWeights w;
  w.input_rate_per_kPa2 = 0.05;
  MpcLimits l;
  l.pressure_step_max_kPa = 4.0;
  MpcSolver<float, 20, float> solver;
  ASSERT_EQ(solver.configure(m, w, l, MpcSettings{}), ConfigStatus::kOk);
  const float p_max = static_cast<float>(l.pressure_max_kPa);
  model::StateVector<float> x(0.0f, 0.0f, 68.95f, 68.95f);
  model::InputVector<float> u(68.95f, 68.95f);
  // Beyond reach (the box gives alpha_3 P_max = -1.18 rad): both inputs at their box along the whole horizon.
  const auto beyond_left = constant_reference<float, 20>(-1.3f, 0.0f, p_max);
  const auto beyond_right = constant_reference<float, 20>(1.3f, p_max, 0.0f);
  bool box_set = false;
  for (int k = 0; k < 300; ++k) {
    const auto& sol = solver.solve(x, u, beyond_left);
    u = sol.first_input;
    x = plant.step(x, u);
    box_set = sol.status == SolveStatus::kSolved && sol.inputs.row(0).maxCoeff() < 1e-3f &&
              sol.inputs.row(1).minCoeff() > p_max - 1e-3f;
  }
  ASSERT_TRUE(box_set);  // the set this test is about
  int exhausted = 0;
  for (int k = 0; k < 10; ++k) {
    const auto& sol = solver.solve(x, u, beyond_right);
    EXPECT_LE(sol.work, kDefaultWorkBudget);
    exhausted += sol.budget_exhausted;
    u = sol.first_input;
    x = plant.step(x, u);
  }
  std::printf("after the flip: %d of 10 solves out of budget, P_D %.2f %.2f kPa\n", exhausted,
              static_cast<double>(u(0)), static_cast<double>(u(1)));
  EXPECT_GT(exhausted, 0);  // the set is too large for one budget (else this test tests nothing)
  // On its way at the rate limit (4 kPa per step) after at most two solves: measured 36.0 and 101.9 kPa; the
  // stalled solver held 0 and 137.9.
  EXPECT_GT(u(0), 30.0f);
  EXPECT_LT(u(1), 108.0f);
}

// The defect of issue 11: when the final active set is empty (a settled sample), the float32 solver returned
// u_free = -H^-1 q (or the shifted iterate) without its refinement from the true KKT residuals, off by
// 0.056 kPa at the median. Settled samples of the paper's closed loop (the last samples of each 1 s step),
// float32 throughout with the default settings, against the exact reference.
TEST(MpcSolve, SettledClosedLoopSamplesMatchTheExactSolver) {
  const double dt = 1.0 / 300.0;
  const double seconds_per_step = 1.0;
  const auto m = mpc_test::scenario_model(dt);
  MpcSolver<float, 20, float> solver;
  ASSERT_EQ(solver.configure(m, MpcWeights{}, MpcLimits{}, MpcSettings{}), ConfigStatus::kOk);
  const int per_step = static_cast<int>(std::lround(seconds_per_step / dt));
  int n = 0;
  int checked = 0;
  double worst_gap = 0.0;
  double worst_input = 0.0;
  mpc_test::run_closed_loop(
      dt, seconds_per_step,
      [&](const model::StateVector<double>& x, const model::InputVector<double>& u, double goal) {
        const auto t = mpc_test::pressure_targets(goal, mpc_test::kStiffnessPressure_kPa);
        const auto& sol = solver.solve(x.cast<float>(), u.cast<float>(),
                                       constant_reference<float, 20>(static_cast<float>(t.theta_goal_rad),
                                                                     static_cast<float>(t.pressure_target0_kPa),
                                                                     static_cast<float>(t.pressure_target1_kPa)));
        const model::InputVector<double> applied = sol.first_input.cast<double>();
        if (n++ % per_step >= per_step - 12) {  // settled: the last 40 ms of each step
          Problem p;
          p.model = m;
          p.x0 = x;
          p.previous_input = u;
          p.reference.assign(20, t);
          const auto exact = mpc_test::solve_reference(p);
          if (exact.converged) {
            // Settled at the targets, the optimum is close to zero: the gap is relative to max(J*, 1).
            const double gap = (mpc_test::evaluate_cost(p, sol.inputs.cast<double>()) - exact.objective) /
                               std::max(exact.objective, 1.0);
            worst_gap = std::max(worst_gap, gap);
            worst_input = std::max(worst_input, (applied - exact.inputs.col(0)).cwiseAbs().maxCoeff());
            ++checked;
          }
        }
        return applied;
      });
  std::printf("settled samples: %d, worst objective gap %.3g, worst first-input difference %.3g kPa\n", checked,
              worst_gap, worst_input);
  EXPECT_GE(checked, 100);
  EXPECT_LE(worst_gap, 1e-6);     // measured 2.9e-9
  EXPECT_LE(worst_input, 0.01);   // measured 0.0023 kPa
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
