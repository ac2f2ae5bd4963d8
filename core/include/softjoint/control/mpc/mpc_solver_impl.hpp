#pragma once
// The bodies of MpcSolverCore::configure() and solve(). Included by the translation unit that instantiates the
// solver the controller and the firmware run (core/src/control/mpc/mpc_solver_float20.cpp, compiled at -O2 on
// the firmware whatever the rest of the image is built for) and by code that needs another instantiation
// (tests, benchmarks). Everything else includes mpc_solver.hpp only, whose extern template declarations keep
// MpcSolver<float, 20, float> out of their translation units.

#include "softjoint/control/mpc/mpc_solver.hpp"

namespace softjoint::control::mpc {

template <typename Scalar, int T>
ConfigStatus MpcSolverCore<Scalar, T>::configure(const model::DiscreteModel<double>& m, const MpcWeights& w,
                                                 const MpcLimits& l, const MpcSettings& s) {
  configured_ = false;
  has_warm_start_ = false;
  previous_plan_valid_ = false;
  const ConfigStatus status = validate(m, w, l, s);
  if (status != ConfigStatus::kOk) return status;

  // Impulse responses Ad^i Bd, i = 0..T-1: the effect of u[j] on x[j + 1 + i].
  std::array<Eigen::Matrix<double, kNx, kNu>, T> impulse;
  impulse[0] = m.Bd;
  for (size_t i = 1; i < impulse.size(); ++i) impulse[i] = m.Ad * impulse[i - 1];
  for (int k = 1; k <= T; ++k) stage_weight_.col(k - 1) = stage_state_weight(w, k, T).template cast<Scalar>();
  const double ps = 0.5 * (l.pressure_max_kPa - l.pressure_min_kPa);
  // Hessian entry (i, j) in kPa, i = kNu a + ci, j = kNu b + cj: 2 sum_{k > max(a, b)} g_{k-1-a}' Q_k g_{k-1-b}
  // plus the input-rate term 2 W_du D'D (D the first differences, u[-1] fixed: its part is linear, per solve).
  auto hessian_entry = [&](int i, int j) {
    const int a = i / kNu, b = j / kNu;
    double h = 0.0;
    for (int k = (a > b ? a : b) + 1; k <= T; ++k) {
      const model::StateVector<double> q = stage_state_weight(w, k, T);
      const auto gi = impulse[static_cast<size_t>(k - 1 - a)].col(i % kNu);
      const auto gj = impulse[static_cast<size_t>(k - 1 - b)].col(j % kNu);
      h += 2.0 * gi.dot(q.asDiagonal() * gj);
    }
    const double c = 2.0 * w.input_rate_per_kPa2;
    if (c > 0.0) {
      if (i == j) h += (a + 1 < T) ? 2.0 * c : c;
      if (i - j == kNu || j - i == kNu) h -= c;
    }
    return h;
  };
  // Scaled Hessian: u = ps u_s, cost / c with c the largest diagonal.
  double c = 0.0;
  for (int i = 0; i < kN; ++i) c = std::fmax(c, hessian_entry(i, i) * ps * ps);
  if (!(c > 0.0) || !std::isfinite(c)) return ConfigStatus::kSingularSystem;
  for (int i = 0; i < kN; ++i) {
    for (int j = 0; j <= i; ++j) hinv_[packed(i, j)] = static_cast<Scalar>(hessian_entry(i, j) * ps * ps / c);
  }
  if (!invert_packed_in_place()) return ConfigStatus::kSingularSystem;
  // The angle rows: theta[k] = theta_free[k] + sum_{j <= k} g_{k-j} u[j] (Toeplitz), scaled inputs.
  for (int i = 0; i < T; ++i) {
    for (int ci = 0; ci < kNu; ++ci) {
      angle_impulse_[ix(kNu * i + ci)] = static_cast<Scalar>(impulse[ix(i)](model::kTheta, ci) * ps);
    }
  }
  // M = G H^-1 (row k: H^-1 times row k of G) and N = G H^-1 G'.
  for (int k = 0; k < T; ++k) {
    for (int q = 0; q < kN; ++q) {
      Scalar v = Scalar(0);
      for (int col = 0; col < kNu * (k + 1); ++col) v += angle_entry(k, col) * hinv(col, q);
      angle_hinv_[ix(k * kN + q)] = v;
    }
  }
  for (int k1 = 0; k1 < T; ++k1) {
    for (int k2 = 0; k2 <= k1; ++k2) {
      Scalar v = Scalar(0);
      for (int col = 0; col < kNu * (k2 + 1); ++col) v += angle_hinv_[ix(k1 * kN + col)] * angle_entry(k2, col);
      angle_gram_[ix(k1 * (k1 + 1) / 2 + k2)] = v;
    }
  }
  bool finite = true;
  for (const Scalar v : hinv_) finite = finite && std::isfinite(v);
  for (const Scalar v : angle_hinv_) finite = finite && std::isfinite(v);
  if (!finite) return ConfigStatus::kSingularSystem;

  ad_ = m.Ad.template cast<Scalar>();
  bd_ = m.Bd.template cast<Scalar>();
  pressure_scale_ = static_cast<Scalar>(ps);
  gradient_scale_ = static_cast<Scalar>(ps / c);  // d(cost/c)/d(u_s) = (ps / c) d(cost)/d(u)
  penalty_ = static_cast<Scalar>(w.angle_violation_per_rad);
  penalty_scaled_ = static_cast<Scalar>(w.angle_violation_per_rad / c);
  input_rate_weight_ = static_cast<Scalar>(w.input_rate_per_kPa2);
  tolerance_ = static_cast<Scalar>(s.tolerance > 0.0 ? s.tolerance : default_tolerance<Scalar>());
  dependent_pivot_ = static_cast<Scalar>(s.dependent_pivot > 0.0 ? s.dependent_pivot
                                                                 : default_dependent_pivot<Scalar>());
  max_iterations_ = s.max_iterations;
  budget_ = s.work_budget;
  warm_start_enabled_ = s.warm_start;
  p_min_ = static_cast<Scalar>(l.pressure_min_kPa);
  p_max_ = static_cast<Scalar>(l.pressure_max_kPa);
  dp_max_ = static_cast<Scalar>(l.pressure_step_max_kPa);
  theta_min_ = static_cast<Scalar>(l.theta_min_rad);
  theta_max_ = static_cast<Scalar>(l.theta_max_rad);
  configured_ = true;
  return ConfigStatus::kOk;
}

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
    const SetResult r = solve_equality_set();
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
ConfigStatus MpcSolver<Scalar, T, Work>::configure(const model::DiscreteModel<double>& m, const MpcWeights& w,
                                                   const MpcLimits& l, const MpcSettings& s) {
  return core_.configure(m, w, l, s);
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
