// Proof of correctness against the exact reference (reference_qp.hpp): 500 random instances, KKT residuals of
// the reference, objective gaps of the solver in float and double, and closed-loop tracking.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <vector>

#include "mpc_scenario.hpp"
#include "random_problems.hpp"
#include "reference_qp.hpp"
#include "softjoint/control/mpc/mpc_solver_impl.hpp"

namespace softjoint::control::mpc {
namespace {

using mpc_test::Problem;

constexpr int kInstances = 500;
// Cold-started random instances need up to a few hundred active-set steps; the cap is only a safety net here.
constexpr int kAccuracyCap = 2000;

struct GapStats {
  std::vector<double> gaps;
  int capped = 0;
  double worst_solved = 0.0;
  double worst_violation = 0.0;
};

template <typename S, typename Work = double>
double solver_gap(const Problem& p, double exact_objective, GapStats* out) {
  MpcSettings s;
  s.max_iterations = kAccuracyCap;
  s.work_budget = 0;  // to convergence: the accuracy of the method, not of the budget
  MpcSolver<S, 20, Work> solver;
  EXPECT_EQ(solver.configure(p.model, p.weights, p.limits, s), ConfigStatus::kOk);
  Reference<S, 20> r;
  for (size_t k = 0; k < r.size(); ++k) {
    r[k] = StageReference<S>{static_cast<S>(p.reference[k].theta_goal_rad),
                             static_cast<S>(p.reference[k].pressure_target0_kPa),
                             static_cast<S>(p.reference[k].pressure_target1_kPa)};
  }
  const auto& sol = solver.solve(p.x0.cast<S>(), p.previous_input.cast<S>(), r);
  const Eigen::MatrixXd inputs = sol.inputs.template cast<double>();
  // The solver's inputs are feasible, so the gap is >= 0 up to rounding and the reference's own accuracy
  // (its interior point stops at ~1e-8 relative in the objective).
  const double gap = (mpc_test::evaluate_cost(p, inputs) - exact_objective) / exact_objective;
  out->gaps.push_back(gap);
  out->worst_violation = std::max(out->worst_violation, mpc_test::hard_constraint_violation(p, inputs));
  if (sol.status == SolveStatus::kSolved) {
    out->worst_solved = std::max(out->worst_solved, gap);
  } else {
    ++out->capped;
  }
  return gap;
}

void summarize(const char* name, GapStats* g) {
  std::sort(g->gaps.begin(), g->gaps.end());
  std::printf("%s: gap median %.3g p95 %.3g max %.3g, worst solved %.3g, not solved %d of %zu, worst violation %.3g kPa\n",
              name, g->gaps[g->gaps.size() / 2], g->gaps[g->gaps.size() * 95 / 100], g->gaps.back(), g->worst_solved,
              g->capped, g->gaps.size(), g->worst_violation);
}

double median(const std::vector<double>& sorted) { return sorted[sorted.size() / 2]; }

// One exact solve per instance, shared by the solvers: float with double internals (the host default), float32
// throughout (the firmware's), double; dt alternates between 1/300 s and 1 ms. Issue 3 asks for 1e-4 (median)
// and 1e-3 (every instance) in float32, 1e-6 in double. The dual method terminates, so no instance may end at
// the (generous) cap. The few instances on which the reference interior point method itself stalls are counted
// and bounded here rather than hidden.
TEST(MpcAccuracy, MatchesTheExactSolverOn500RandomInstancesInFloatAndDouble) {
  std::mt19937 rng(1234u);
  GapStats f;
  GapStats f32;
  GapStats d;
  int reference_stalled = 0;
  for (int i = 0; i < kInstances; ++i) {
    const double dt = (i % 2 == 0) ? 1.0 / 300.0 : 1e-3;
    const Problem p = mpc_test::random_problem(rng, dt, 20);
    const mpc_test::ReferenceSolution exact = mpc_test::solve_reference(p);
    if (!exact.converged) {
      ++reference_stalled;
      continue;
    }
    // The reference is a KKT point: stationary, primal and dual feasible, complementary (scaled units).
    EXPECT_LE(exact.kkt.stationarity, 1e-7) << "instance " << i;
    EXPECT_LE(exact.kkt.primal_infeasibility, 1e-9) << "instance " << i;
    EXPECT_LE(exact.kkt.dual_infeasibility, 0.0) << "instance " << i;
    EXPECT_LE(exact.kkt.complementarity, 1e-8) << "instance " << i;
    EXPECT_GE(solver_gap<float>(p, exact.objective, &f), -1e-6) << "instance " << i;
    EXPECT_GE((solver_gap<float, float>(p, exact.objective, &f32)), -1e-5) << "instance " << i;
    EXPECT_GE(solver_gap<double>(p, exact.objective, &d), -1e-7) << "instance " << i;
  }
  summarize("float (double internals)", &f);
  summarize("float32 throughout", &f32);
  summarize("double", &d);
  std::printf("reference stalled on %d of %d\n", reference_stalled, kInstances);
  EXPECT_LE(reference_stalled, kInstances / 50);
  EXPECT_LE(median(f.gaps), 1e-4);
  EXPECT_LE(f.worst_solved, 1e-3);
  EXPECT_EQ(f.capped, 0);
  EXPECT_LE(f.worst_violation, 1e-4);
  // float32 throughout (the firmware's solver): the same targets. Cold starts whose unconstrained optimum lies
  // hundreds of box widths away used to lose digits in the dual steps (9 to 13 of 494 unsolved, worst 4.35);
  // the drift checks and re-solves of the set (resolve_set) bring every one here to convergence (measured: 0 of
  // 492, worst 2.5e-4). One instance of benchmarks/mpc_report's set still cycles to the cap within 1e-4 of the
  // optimum (mpc_float32_instances_test.cpp): one is allowed.
  EXPECT_LE(median(f32.gaps), 1e-4);
  EXPECT_LE(f32.gaps.back(), 1e-3);
  EXPECT_LE(f32.capped, 1);
  EXPECT_LE(f32.worst_violation, 1e-4);
  EXPECT_LE(median(d.gaps), 1e-6);
  EXPECT_LE(d.worst_solved, 1e-6);
  EXPECT_EQ(d.capped, 0);
  EXPECT_LE(d.worst_violation, 1e-9);
}

// Closed loop on the paper's steps (shortened to 0.25 s per step to keep the sanitizer run short; the full 2 s per
// step runs in the benchmark): tracking with the solver matches tracking with the exact solver.
TEST(MpcAccuracy, ClosedLoopTrackingMatchesTheExactSolver) {
  const double dt = 1.0 / 300.0;
  const double seconds_per_step = 0.25;
  const auto m = mpc_test::scenario_model(dt);
  // The same loop with the solver under test; returns the IAE and counts the solves that did not finish.
  auto run_with = [&](auto& solver, int* not_solved) {
    using S = float;
    return mpc_test::run_closed_loop(
        dt, seconds_per_step,
        [&](const model::StateVector<double>& x, const model::InputVector<double>& u, double goal) {
          const auto t = mpc_test::pressure_targets(goal, mpc_test::kStiffnessPressure_kPa);
          const auto& sol = solver.solve(x.cast<S>(), u.cast<S>(),
                                         constant_reference<S, 20>(static_cast<S>(t.theta_goal_rad),
                                                                   static_cast<S>(t.pressure_target0_kPa),
                                                                   static_cast<S>(t.pressure_target1_kPa)));
          *not_solved += sol.status != SolveStatus::kSolved;
          return model::InputVector<double>(sol.first_input.template cast<double>());
        });
  };
  // The method to convergence (no work budget), and the firmware's solver at the default budget.
  MpcSettings unbounded;
  unbounded.work_budget = 0;
  MpcSolver<float, 20> solver;
  MpcSolver<float, 20, float> solver32;
  MpcSolver<float, 20, float> budgeted;
  ASSERT_EQ(solver.configure(m, MpcWeights{}, MpcLimits{}, unbounded), ConfigStatus::kOk);
  ASSERT_EQ(solver32.configure(m, MpcWeights{}, MpcLimits{}, unbounded), ConfigStatus::kOk);
  ASSERT_EQ(budgeted.configure(m, MpcWeights{}, MpcLimits{}, MpcSettings{}), ConfigStatus::kOk);
  int not_solved = 0;
  int not_solved32 = 0;
  int not_solved_budget = 0;
  const double iae = run_with(solver, &not_solved);
  const double iae32 = run_with(solver32, &not_solved32);
  const double iae_budget = run_with(budgeted, &not_solved_budget);
  const double iae_exact = mpc_test::run_closed_loop(
      dt, seconds_per_step,
      [&](const model::StateVector<double>& x, const model::InputVector<double>& u, double goal) {
        Problem p;
        p.model = m;
        p.x0 = x;
        p.previous_input = u;
        p.reference.assign(20, mpc_test::pressure_targets(goal, mpc_test::kStiffnessPressure_kPa));
        return model::InputVector<double>(mpc_test::solve_reference(p).inputs.col(0));
      });
  EXPECT_GT(iae_exact, 0.01);  // the steps do produce tracking error
  std::printf("closed loop IAE %.6f rad s (float32 throughout %.6f, at the default budget %.6f), exact %.6f, "
              "ratio %.6f (%.6f, %.6f), %d (%d, %d) solves at the cap or the budget\n", iae, iae32, iae_budget,
              iae_exact, iae / iae_exact, iae32 / iae_exact, iae_budget / iae_exact, not_solved, not_solved32,
              not_solved_budget);
  EXPECT_NEAR(iae / iae_exact, 1.0, 0.005);
  EXPECT_NEAR(iae32 / iae_exact, 1.0, 0.005);
  // The default cap (25) is reached only in the first few samples after each goal step (the inputs are then
  // feasible but not yet optimal, and the tracking is unaffected).
  EXPECT_LT(not_solved, mpc_test::scenario_samples(dt, seconds_per_step) / 10);
  EXPECT_LT(not_solved32, mpc_test::scenario_samples(dt, seconds_per_step) / 10);
  // At the default budget the first solves after each goal step end early (they would need 20-25 dual steps
  // of 20-40 k instructions each): the price in tracking, measured on these 0.25 s steps (mostly transient),
  // is an IAE 4.1 % above the exact solver (measured 1.0406; 1.0598 before the warm start's drops became
  // O(n^2) multiplier updates and dual steps stopped reserving a refinement); bounded here so that it cannot
  // grow unnoticed.
  EXPECT_LE(iae_budget / iae_exact, 1.055);
  EXPECT_LT(not_solved_budget, mpc_test::scenario_samples(dt, seconds_per_step) / 4);
}

}  // namespace
}  // namespace softjoint::control::mpc
