#pragma once
// The bodies of MpcSolverCore::solve() and MpcSolver::solve(). Included by the translation unit that
// instantiates the solver the controller and the firmware run (core/src/control/mpc/mpc_solver_float20.cpp,
// compiled at -O2 on the firmware whatever the rest of the image is built for); code that needs another
// instantiation (tests, benchmarks) includes mpc_solver_impl.hpp, which has configure() too. Everything else
// includes mpc_solver.hpp only, whose extern template declarations keep MpcSolver<float, 20, float> out of
// their translation units.

#include "softjoint/control/mpc/mpc_solver.hpp"

namespace softjoint::control::mpc {

template <typename Scalar, int T>
const typename MpcSolverCore<Scalar, T>::Solution& MpcSolverCore<Scalar, T>::solve(
    const model::StateVector<Scalar>& x0, const model::InputVector<Scalar>& previous_input,
    const Reference<Scalar, T>& reference) {
  solution_.iterations = 0;
  solution_.primal_residual = Scalar(0);
  solution_.dual_residual = Scalar(0);
  solution_.budget_exhausted = false;
  solution_.used_previous_plan = false;
  work_ = 0;
  budget_exhausted_ = false;
  resolved_at_step_ = -kRefineEverySteps;
  const model::InputVector<Scalar> u_prev = effective_previous_input(previous_input);
  for (int k = 0; k < T; ++k) {
    reference_(0, k) = reference[ix(k)].theta_goal_rad;
    reference_(1, k) = reference[ix(k)].pressure_target0_kPa;
    reference_(2, k) = reference[ix(k)].pressure_target1_kPa;
  }
  if (!configured_) return hold(x0, u_prev, SolveStatus::kNotConfigured);
  if (!x0.allFinite() || !previous_input.allFinite() || !reference_.allFinite()) {
    has_warm_start_ = false;
    previous_plan_valid_ = false;
    return hold(x0, u_prev, SolveStatus::kNumericalTrouble);
  }
  charge(kWorkPrepare);
  prepare(x0, u_prev);
  SolveStatus status = SolveStatus::kSolved;
  bool refined = false;
  bool out_of_budget = false;
  bool iterate_usable = true;
  if (has_warm_start_ && warm_start_enabled_) {
    shift_active_set();
    const SetResult r = solve_equality_set(false);
    refined = r == SetResult::kRefined;
    out_of_budget = r == SetResult::kOutOfBudget || r == SetResult::kOutOfBudgetRefined;
    iterate_usable = r != SetResult::kOutOfBudget;
    if (r == SetResult::kTrouble) status = SolveStatus::kNumericalTrouble;
  } else {
    charge(kWorkColdStart);
    start_cold();
  }
  if (out_of_budget) {
    // The shifted set was not solved: without a Newton step its iterate is not a plan (the previous plan
    // shifted is used), after one it solves the set before the last drops (the better of the two is used).
    budget_exhausted_ = true;
    status = SolveStatus::kIterationCap;
  } else if (status != SolveStatus::kNumericalTrouble) {
    status = iterate(refined);
  }
  if (status == SolveStatus::kNumericalTrouble) {
    has_warm_start_ = false;
    previous_plan_valid_ = false;
    return hold(x0, u_prev, status);
  }
  if (status == SolveStatus::kSolved) {
    finish(iterate_plan(), status);
  } else {
    finish_early(iterate_usable);
  }
  charge(kWorkTail);
  has_warm_start_ = true;
  previous_plan_valid_ = true;
  solution_.budget_exhausted = budget_exhausted_;
  solution_.work = work_;
  return solution_;
}

template <typename Scalar, int T, typename Work>
const typename MpcSolver<Scalar, T, Work>::Solution& MpcSolver<Scalar, T, Work>::solve(
    const model::StateVector<Scalar>& x0, const model::InputVector<Scalar>& previous_input,
    const Reference<Scalar, T>& reference) {
  if constexpr (std::is_same_v<Scalar, Work>) {
    return core_.solve(x0, previous_input, reference);
  } else {
    Reference<Work, T> r;
    for (size_t k = 0; k < r.size(); ++k) {
      r[k] = StageReference<Work>{static_cast<Work>(reference[k].theta_goal_rad),
                                  static_cast<Work>(reference[k].pressure_target0_kPa),
                                  static_cast<Work>(reference[k].pressure_target1_kPa)};
    }
    const auto& c = core_.solve(x0.template cast<Work>(), previous_input.template cast<Work>(), r);
    solution_.first_input = c.first_input.template cast<Scalar>();
    solution_.inputs = c.inputs.template cast<Scalar>();
    solution_.states = c.states.template cast<Scalar>();
    solution_.status = c.status;
    solution_.iterations = c.iterations;
    solution_.primal_residual = static_cast<Scalar>(c.primal_residual);
    solution_.dual_residual = static_cast<Scalar>(c.dual_residual);
    solution_.objective = static_cast<Scalar>(c.objective);
    solution_.previous_input_outside_box = c.previous_input_outside_box;
    solution_.budget_exhausted = c.budget_exhausted;
    solution_.used_previous_plan = c.used_previous_plan;
    solution_.work = c.work;
    return solution_;
  }
}

}  // namespace softjoint::control::mpc
