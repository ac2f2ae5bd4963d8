#pragma once
// The joint MPC solver: the condensed QP in the 2T inputs, solved exactly by a dual active-set method
// (primal-dual active set / semismooth Newton on the dual) over precomputed factorizations, warm-started from
// the previous solution's active set shifted by one stage, in fixed memory.
//
// Why this shape (measured; see benchmarks/ and the report in README):
// - Condensed: 2 inputs x T stages leaves 2T = 40 variables. The constraint rows A = [I; D; G] stack the input
//   box, the first differences D (the rate limit, which couples consecutive inputs) and the input-to-angle map
//   G. H^-1 and W = A H^-1 A' are computed once at configure time, so a solve is: the gradient by an O(T)
//   adjoint recursion, the unconstrained minimizer u_free = -H^-1 q, then active-set iterations that each
//   factorize only W restricted to the active rows (no active rows: no factorization at all, the common case
//   in steady state). An ADMM on the same splitting was tried first and abandoned: the Hessian's eigenvalues
//   span 3e4 (the inputs of the last stages barely matter within 67 ms), and ADMM needed hundreds of iterations
//   warm-started, thousands cold, for 1e-3 in the objective.
// - Exact: when the active set repeats, the KKT conditions hold up to the linear solve; the soft angle rows
//   have multipliers bounded by the L1 penalty (rows beyond the penalty are "saturated": fixed multiplier,
//   violated limit), which is exactly the exact-penalty formulation without slack variables.
// - Scaled: pressures in units of (P_max - P_min)/2 and the cost divided by the largest Hessian diagonal. In
//   kPa the Hessian spans Q ~ 5e3 / rad^2 against S ~ 0.05 / kPa^2 (five decades); scaled, its diagonal is
//   within two decades and float32 reaches the accuracy of the tests.
// - Hard guarantee at any iteration count: the final inputs are projected onto {box} x {rate} by sequential
//   clamping of each stage into [max(P_min, u[k-1] - dP), min(P_max, u[k-1] + dP)], which is never empty once
//   u[-1] lies within dP of the box. A P_D[-1] further outside is first clamped to [P_min - dP, P_max + dP]:
//   the pressure box then wins over the rate limit for the first step, and the solution says so.
//
// Usage:
//   MpcSolver<float, 20> mpc;   // ~60 KB for float, T = 20 (W dominates); keep it static, not on a task stack
//   if (mpc.configure(discrete_model, weights, limits, settings) != ConfigStatus::kOk) ...
//   const auto& sol = mpc.solve(x0, last_applied_input, constant_reference<float, 20>(goal, pt0, pt1));
//   apply(sol.first_input);

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>

#include "softjoint/control/mpc/condensed_qp.hpp"
#include "softjoint/control/mpc/mpc_types.hpp"
#include "softjoint/model/joint_model.hpp"

namespace softjoint::control::mpc {

template <typename Scalar>
constexpr double default_tolerance() {
  return sizeof(Scalar) >= sizeof(double) ? 1e-9 : 1e-4;
}
inline constexpr int kRefinementPasses = 2;
template <typename Scalar>
constexpr double default_regularization() {
  return sizeof(Scalar) >= sizeof(double) ? 1e-12 : 1e-7;
}

// Everything in one scalar type. Use MpcSolver below unless you know the precision suffices (see there).
template <typename Scalar, int T = 20>
class MpcSolverCore {
 public:
  static_assert(T >= 2, "the horizon needs at least two stages");
  static constexpr int kNx = model::kStates;
  static constexpr int kNu = model::kInputs;
  static constexpr int kN = kNu * T;          // decision variables (scaled inputs)
  static constexpr int kRows = 2 * kN + T;    // box rows, rate rows, angle rows
  using Vec = Eigen::Matrix<Scalar, kN, 1>;
  using RowVec = Eigen::Matrix<Scalar, kRows, 1>;
  using Solution = MpcSolution<Scalar, T>;

  // Validates everything, condenses the problem and precomputes H^-1 and W (in double). Not real-time: call it
  // at start-up and when the model, weights, limits or dt change. On failure the solver stays (or becomes)
  // unconfigured and solve() holds the previous input.
  ConfigStatus configure(const model::DiscreteModel<double>& m, const MpcWeights& w, const MpcLimits& l,
                         const MpcSettings& s) {
    configured_ = false;
    has_warm_start_ = false;
    const ConfigStatus status = validate(m, w, l, s);
    if (status != ConfigStatus::kOk) return status;

    CondensedQp<T> qp;
    build_condensed_qp<T>(m, w, &qp);
    const double ps = 0.5 * (l.pressure_max_kPa - l.pressure_min_kPa);
    // Scaled Hessian: u = ps u_s, cost / c with c the largest diagonal.
    double c = (qp.hessian.diagonal() * (ps * ps)).maxCoeff();
    if (!(c > 0.0) || !std::isfinite(c)) c = 1.0;
    const Eigen::Matrix<double, kN, kN> hessian = qp.hessian * (ps * ps / c);
    const Eigen::Matrix<double, T, kN> angle_map = qp.angle_map * ps;
    const Eigen::LLT<Eigen::Matrix<double, kN, kN>> llt(hessian);
    if (llt.info() != Eigen::Success) return ConfigStatus::kSingularSystem;
    const Eigen::Matrix<double, kN, kN> inverse = llt.solve(Eigen::Matrix<double, kN, kN>::Identity());
    if (!inverse.allFinite()) return ConfigStatus::kSingularSystem;

    hessian_inverse_ = inverse.template cast<Scalar>();
    angle_map_ = angle_map.template cast<Scalar>();
    // W = A H^-1 A', column by column: W e_j = A (H^-1 A' e_j). Built in double, stored in Scalar.
    {
      Eigen::Matrix<double, kRows, 1> unit;
      Eigen::Matrix<double, kN, 1> at_unit;
      Eigen::Matrix<double, kN, 1> hinv_at;
      for (int j = 0; j < kRows; ++j) {
        unit.setZero();
        unit(j) = 1.0;
        at_unit = unit.template head<kN>();
        const auto rate = unit.template segment<kN>(kN);
        at_unit.template head<kN - kNu>() += rate.template head<kN - kNu>() - rate.template tail<kN - kNu>();
        at_unit.template tail<kNu>() += rate.template tail<kNu>();
        at_unit += angle_map.transpose() * unit.template tail<T>();
        hinv_at = inverse * at_unit;
        Eigen::Matrix<double, kRows, 1> col;
        col.template head<kN>() = hinv_at;
        col.template segment<kNu>(kN) = hinv_at.template head<kNu>();
        col.template segment<kN - kNu>(kN + kNu) = hinv_at.template tail<kN - kNu>() - hinv_at.template head<kN - kNu>();
        col.template tail<T>() = angle_map * hinv_at;
        w_columns_[static_cast<size_t>(j)] = col.template cast<Scalar>();
      }
    }
    ad_ = m.Ad.template cast<Scalar>();
    bd_ = m.Bd.template cast<Scalar>();
    for (int k = 1; k <= T; ++k) stage_weight_.col(k - 1) = stage_state_weight(w, k, T).template cast<Scalar>();
    pressure_scale_ = static_cast<Scalar>(ps);
    gradient_scale_ = static_cast<Scalar>(ps / c);  // d(cost/c)/d(u_s) = (ps / c) d(cost)/d(u)
    penalty_ = static_cast<Scalar>(w.angle_violation_per_rad);
    penalty_scaled_ = static_cast<Scalar>(w.angle_violation_per_rad / c);
    input_rate_weight_ = static_cast<Scalar>(w.input_rate_per_kPa2);
    tolerance_ = static_cast<Scalar>(s.tolerance > 0.0 ? s.tolerance : default_tolerance<Scalar>());
    regularization_ = static_cast<Scalar>(s.regularization > 0.0 ? s.regularization
                                                                 : default_regularization<Scalar>());
    max_iterations_ = s.max_iterations;
    warm_start_enabled_ = s.warm_start;
    p_min_ = static_cast<Scalar>(l.pressure_min_kPa);
    p_max_ = static_cast<Scalar>(l.pressure_max_kPa);
    dp_max_ = static_cast<Scalar>(l.pressure_step_max_kPa);
    theta_min_ = static_cast<Scalar>(l.theta_min_rad);
    theta_max_ = static_cast<Scalar>(l.theta_max_rad);
    configured_ = true;
    return ConfigStatus::kOk;
  }

  // One MPC step. x0: the measured (filtered) state; previous_input: P_D[-1], the input applied last;
  // reference: stages 1..T. Never allocates; the time is bounded by max_iterations. The returned reference
  // stays valid until the next call.
  const Solution& solve(const model::StateVector<Scalar>& x0, const model::InputVector<Scalar>& previous_input,
                        const Reference<Scalar, T>& reference) {
    solution_.iterations = 0;
    solution_.primal_residual = Scalar(0);
    solution_.dual_residual = Scalar(0);
    const model::InputVector<Scalar> u_prev = effective_previous_input(previous_input);
    for (int k = 0; k < T; ++k) {
      reference_(0, k) = reference[static_cast<size_t>(k)].theta_goal_rad;
      reference_(1, k) = reference[static_cast<size_t>(k)].pressure_target0_kPa;
      reference_(2, k) = reference[static_cast<size_t>(k)].pressure_target1_kPa;
    }
    if (!configured_) return hold(x0, u_prev, SolveStatus::kNotConfigured);
    if (!x0.allFinite() || !previous_input.allFinite() || !reference_.allFinite()) {
      has_warm_start_ = false;
      return hold(x0, u_prev, SolveStatus::kNumericalTrouble);
    }
    prepare(x0, u_prev);
    SolveStatus status = SolveStatus::kSolved;
    if (has_warm_start_ && warm_start_enabled_) {
      shift_active_set();
      if (!make_dual_feasible()) status = SolveStatus::kNumericalTrouble;
    } else {
      role_.fill(kRoleFree);
      n_active_ = 0;
      y_.setZero();
      a_ = a_free_;
    }
    if (status != SolveStatus::kNumericalTrouble) status = iterate();
    if (status == SolveStatus::kNumericalTrouble) {
      has_warm_start_ = false;
      return hold(x0, u_prev, status);
    }
    has_warm_start_ = true;
    // u = u_free - H^-1 A' y
    multiply_a_transpose(y_, &work_);
    u_ = u_free_ - hessian_inverse_ * work_;
    finish(x0, u_prev, pressure_scale_ * u_, status);
    return solution_;
  }

  // Drops the warm start (e.g. after a mode change); the next solve starts from an empty active set.
  void reset_warm_start() { has_warm_start_ = false; }
  // Changes the cap without re-configuring (e.g. to spend a spare time budget).
  void set_max_iterations(int n) { max_iterations_ = n < 1 ? 1 : n; }
  int max_iterations() const { return max_iterations_; }
  bool configured() const { return configured_; }
  const Solution& solution() const { return solution_; }

 private:
  // Roles of the constraint rows in the dual active set. Soft (angle) rows can also be saturated: the limit
  // is violated and the multiplier sits at the L1 penalty.
  enum : signed char { kRoleFree = 0, kRoleActive = 1, kRoleSaturated = 2 };

  // P_D[-1] clamped to [P_min - dP, P_max + dP], the set from which the box can be reached in one step.
  model::InputVector<Scalar> effective_previous_input(const model::InputVector<Scalar>& p) {
    model::InputVector<Scalar> e;
    bool outside = false;
    if (!configured_) {  // no limits known yet: hold what was applied
      for (int i = 0; i < kNu; ++i) e(i) = std::isfinite(p(i)) ? p(i) : Scalar(0);
      solution_.previous_input_outside_box = false;
      return e;
    }
    for (int i = 0; i < kNu; ++i) {
      const Scalar v = std::isfinite(p(i)) ? p(i) : p_min_;
      const Scalar lo = p_min_ - dp_max_;
      const Scalar hi = p_max_ + dp_max_;
      e(i) = v < lo ? lo : (v > hi ? hi : v);
      outside = outside || !(v >= lo && v <= hi);
    }
    solution_.previous_input_outside_box = outside;
    return e;
  }

  // Per-solve data: the free response (inputs zero), the gradient by the adjoint recursion, the bounds and the
  // unconstrained minimizer.
  void prepare(const model::StateVector<Scalar>& x0, const model::InputVector<Scalar>& u_prev) {
    model::StateVector<Scalar> x = x0;
    for (int k = 0; k < T; ++k) {
      x = ad_ * x;
      theta_free_(k) = x(model::kTheta);
      model::StateVector<Scalar> e = x;
      e(model::kTheta) -= reference_(0, k);
      e(model::kP0) -= reference_(1, k);
      e(model::kP1) -= reference_(2, k);
      error_free_.col(k) = stage_weight_.col(k).cwiseProduct(e);
    }
    // gradient of sum_k e_k' W_k e_k wrt u[j] = 2 Bd' lambda_{j+1}, lambda_k = W_k e_k + Ad' lambda_{k+1}.
    model::StateVector<Scalar> lambda = model::StateVector<Scalar>::Zero();
    for (int k = T - 1; k >= 0; --k) {
      lambda = error_free_.col(k) + ad_.transpose() * lambda;
      gradient_.template segment<kNu>(kNu * k) = (Scalar(2) * gradient_scale_) * (bd_.transpose() * lambda);
    }
    if (input_rate_weight_ > Scalar(0)) {
      gradient_.template head<kNu>() -= (Scalar(2) * gradient_scale_ * input_rate_weight_) * u_prev;
    }
    const Scalar inv_ps = Scalar(1) / pressure_scale_;
    lower_.template head<kN>().setConstant(p_min_ * inv_ps);
    upper_.template head<kN>().setConstant(p_max_ * inv_ps);
    lower_.template segment<kN>(kN).setConstant(-dp_max_ * inv_ps);
    upper_.template segment<kN>(kN).setConstant(dp_max_ * inv_ps);
    lower_.template segment<kNu>(kN) += u_prev * inv_ps;
    upper_.template segment<kNu>(kN) += u_prev * inv_ps;
    lower_.template tail<T>() = Eigen::Matrix<Scalar, T, 1>::Constant(theta_min_) - theta_free_;
    upper_.template tail<T>() = Eigen::Matrix<Scalar, T, 1>::Constant(theta_max_) - theta_free_;
    u_free_.noalias() = -(hessian_inverse_ * gradient_);
    multiply_a(u_free_, &a_free_);
  }

  // The previous active set (roles, sides and saturated multipliers), one stage later; the last stage repeats
  // the one before.
  void shift_active_set() {
    auto shift = [this](int offset, int count, int stride) {
      for (int i = 0; i + stride < count; ++i) {
        role_[ix(offset + i)] = role_[ix(offset + i + stride)];
        side_[ix(offset + i)] = side_[ix(offset + i + stride)];
        y_(offset + i) = y_(offset + i + stride);
      }
    };
    shift(0, kN, kNu);
    shift(kN, kN, kNu);
    shift(2 * kN, T, 1);
    n_active_ = 0;
    for (int i = 0; i < kRows; ++i) {
      if (role_[ix(i)] == kRoleActive) active_[ix(n_active_++)] = i;
    }
  }

  // out = A v = [v; D v; G v]
  void multiply_a(const Vec& v, RowVec* out) const {
    out->template head<kN>() = v;
    auto d = out->template segment<kN>(kN);
    d.template head<kNu>() = v.template head<kNu>();
    d.template tail<kN - kNu>() = v.template tail<kN - kNu>() - v.template head<kN - kNu>();
    out->template tail<T>().noalias() = angle_map_ * v;
  }

  // out = A' w
  void multiply_a_transpose(const RowVec& w, Vec* out) const {
    const auto rate = w.template segment<kN>(kN);
    *out = w.template head<kN>();
    out->template head<kN - kNu>() += rate.template head<kN - kNu>() - rate.template tail<kN - kNu>();
    out->template tail<kNu>() += rate.template tail<kNu>();
    out->noalias() += angle_map_.transpose() * w.template tail<T>();
  }

  static bool is_soft(int row) { return row >= 2 * kN; }
  static size_t ix(int i) { return static_cast<size_t>(i); }

  Scalar bound(int i, signed char side) const { return side > 0 ? upper_(i) : lower_(i); }
  // Violation of row i on its worse side (> 0: violated), and that side.
  Scalar violation(int i, signed char* side) const {
    const Scalar over = a_(i) - upper_(i);
    const Scalar under = lower_(i) - a_(i);
    *side = static_cast<signed char>(over >= under ? 1 : -1);
    return over >= under ? over : under;
  }
  // a -= W e_i * dy
  void move_dual(int i, Scalar dy) {
    y_(i) += dy;
    a_ -= dy * w_columns_[ix(i)];
  }

  // Loads W_EE (signs applied) of the current equality set E into kkt_ (lower triangle).
  void load_active_matrix() {
    for (int r = 0; r < n_active_; ++r) {
      const int i = active_[ix(r)];
      for (int c = 0; c <= r; ++c) {
        const int j = active_[ix(c)];
        kkt_[ix(r * kRows + c)] = Scalar(side_[ix(i)] * side_[ix(j)]) * w_columns_[ix(j)](i);
      }
    }
  }

  // Multipliers of the equality set E from scratch (a_E = b_E), given the saturated rows; drops rows whose
  // multiplier comes out with the wrong sign (most negative first) or saturates soft rows beyond the penalty,
  // until the set is dual feasible. Used for the warm start and after un-saturating a row.
  bool make_dual_feasible() {
    for (int guard = 0; guard <= kRows; ++guard) {
      // a = a_free - W y over saturated rows only.
      a_ = a_free_;
      for (int i = 0; i < kRows; ++i) {
        if (role_[ix(i)] != kRoleSaturated) y_(i) = Scalar(0);
        if (y_(i) != Scalar(0)) a_ -= y_(i) * w_columns_[ix(i)];
      }
      if (n_active_ == 0) return a_.allFinite();
      load_active_matrix();
      for (int r = 0; r < n_active_; ++r) {
        const int i = active_[ix(r)];
        rhs_[ix(r)] = Scalar(side_[ix(i)]) * (a_(i) - bound(i, side_[ix(i)]));
      }
      if (!cholesky_solve(n_active_, Scalar(0))) return false;
      int worst = -1;
      Scalar worst_value = Scalar(0);
      for (int r = 0; r < n_active_; ++r) {
        const Scalar mu = dropped_[ix(r)] ? Scalar(-1) : rhs_[ix(r)];
        if (mu < worst_value) {
          worst_value = mu;
          worst = r;
        }
      }
      if (worst < 0) {
        bool saturated = false;
        for (int r = 0; r < n_active_; ++r) {
          const int i = active_[ix(r)];
          if (is_soft(i) && rhs_[ix(r)] > penalty_scaled_) {
            role_[ix(i)] = kRoleSaturated;
            y_(i) = Scalar(side_[ix(i)]) * penalty_scaled_;
            saturated = true;
          }
        }
        if (saturated) {
          compact_active();
          continue;
        }
        for (int r = 0; r < n_active_; ++r) {
          const int i = active_[ix(r)];
          move_dual(i, Scalar(side_[ix(i)]) * rhs_[ix(r)]);
        }
        // Iterative refinement against the primal: a = A u with u = u_free - H^-1 A' y evaluated afresh, so
        // that float32 keeps the active rows at their bounds although W_EE is ill-conditioned.
        for (int pass = 0; pass < kRefinementPasses; ++pass) {
          primal_from_dual();
          for (int r = 0; r < n_active_; ++r) {
            const int i = active_[ix(r)];
            rhs_[ix(r)] = Scalar(side_[ix(i)]) * (a_(i) - bound(i, side_[ix(i)]));
          }
          solve_factored(n_active_);
          for (int r = 0; r < n_active_; ++r) {
            const int i = active_[ix(r)];
            y_(i) += Scalar(side_[ix(i)]) * rhs_[ix(r)];
          }
        }
        primal_from_dual();
        return a_.allFinite();
      }
      role_[ix(active_[ix(worst)])] = kRoleFree;
      compact_active();
    }
    return false;
  }

  // u = u_free - H^-1 A' y and a = A u, from scratch.
  void primal_from_dual() {
    multiply_a_transpose(y_, &work_);
    u_ = u_free_;
    u_.noalias() -= hessian_inverse_ * work_;
    multiply_a(u_, &a_);
  }

  void compact_active() {
    int n = 0;
    for (int r = 0; r < n_active_; ++r) {
      const int i = active_[ix(r)];
      if (role_[ix(i)] == kRoleActive) active_[ix(n++)] = i;
    }
    n_active_ = n;
  }

  // In-place Cholesky of the lower triangle of kkt_ (n x n, row stride kRows) plus eps I, then solves for rhs_.
  // A row that depends on the earlier ones (pivot below a small fraction of its diagonal) is flagged in
  // dropped_ and decoupled with a zero solution component, so a degenerate set cannot produce huge multipliers.
  bool cholesky_solve(int n, Scalar eps) {
    auto at = [this](int r, int c) -> Scalar& { return kkt_[static_cast<size_t>(r * kRows + c)]; };
    const Scalar drop = sizeof(Scalar) >= sizeof(double) ? Scalar(1e-10) : Scalar(1e-6f);
    for (int j = 0; j < n; ++j) {
      const Scalar diag = at(j, j) + eps;
      Scalar d = diag;
      for (int k = 0; k < j; ++k) d -= at(j, k) * at(j, k);
      const bool dependent = !(d > drop * diag);
      dropped_[static_cast<size_t>(j)] = dependent;
      if (dependent) {
        at(j, j) = Scalar(1);
        for (int i = j + 1; i < n; ++i) at(i, j) = Scalar(0);
        continue;
      }
      const Scalar root = std::sqrt(d);
      at(j, j) = root;
      const Scalar inv = Scalar(1) / root;
      for (int i = j + 1; i < n; ++i) {
        Scalar v = at(i, j);
        for (int k = 0; k < j; ++k) v -= at(i, k) * at(j, k);
        at(i, j) = v * inv;
      }
    }
    return solve_factored(n);
  }

  // Solves with the factor left in kkt_ by cholesky_solve(), for rhs_ in place.
  bool solve_factored(int n) {
    auto at = [this](int r, int c) -> Scalar& { return kkt_[static_cast<size_t>(r * kRows + c)]; };
    for (int i = 0; i < n; ++i) {
      Scalar v = rhs_[static_cast<size_t>(i)];
      for (int k = 0; k < i; ++k) v -= at(i, k) * rhs_[static_cast<size_t>(k)];
      rhs_[static_cast<size_t>(i)] = dropped_[static_cast<size_t>(i)] ? Scalar(0) : v / at(i, i);
    }
    for (int i = n - 1; i >= 0; --i) {
      Scalar v = rhs_[static_cast<size_t>(i)];
      for (int k = i + 1; k < n; ++k) v -= at(k, i) * rhs_[static_cast<size_t>(k)];
      rhs_[static_cast<size_t>(i)] = dropped_[static_cast<size_t>(i)] ? Scalar(0) : v / at(i, i);
    }
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(rhs_[static_cast<size_t>(i)])) return false;
    }
    return true;
  }

  // Goldfarb-Idnani dual active-set steps: add the most violated constraint, keeping the multipliers dual
  // feasible (>= 0, <= penalty on soft rows), dropping blocking rows on the way. One step = one factorization.
  SolveStatus iterate() {
    const Scalar huge = std::numeric_limits<Scalar>::max();
    int steps = 0;
    int target = -1;
    bool fresh = true;  // y and a come from a solve from scratch (not from incremental steps)
    signed char target_side = 0;
    while (true) {
      if (target < 0) {
        // Optimality check: the most violated free row; a saturated row that is no longer violated is freed.
        Scalar worst = tolerance_;
        bool freed = false;
        for (int i = 0; i < kRows; ++i) {
          if (role_[ix(i)] == kRoleActive) continue;
          signed char side;
          const Scalar v = violation(i, &side);
          if (role_[ix(i)] == kRoleSaturated) {
            if (Scalar(side_[ix(i)]) * (a_(i) - bound(i, side_[ix(i)])) < -tolerance_) {
              role_[ix(i)] = kRoleFree;
              y_(i) = Scalar(0);
              freed = true;
            }
            continue;
          }
          if (v > worst) {
            worst = v;
            target = i;
            target_side = side;
          }
        }
        if (freed) {
          ++steps;
          solution_.iterations = steps;
          if (!make_dual_feasible()) return SolveStatus::kNumericalTrouble;
          if (steps >= max_iterations_) break;
          target = -1;
          continue;
        }
        if (target < 0) {
          if (!fresh) {
            // The incremental updates of y and a drift (visibly in float): re-solve the final set from scratch
            // and look again before declaring it optimal.
            if (!make_dual_feasible()) return SolveStatus::kNumericalTrouble;
            fresh = true;
            continue;
          }
          compute_residuals();
          return SolveStatus::kSolved;
        }
        side_[ix(target)] = target_side;
      }
      if (steps >= max_iterations_) break;
      ++steps;
      fresh = false;
      solution_.iterations = steps;
      // Direction: d mu_E = -W_EE^-1 W_Ep (signs applied); schur = W_pp + W_pE d mu_E.
      const signed char sp = side_[ix(target)];
      if (n_active_ > 0) {
        load_active_matrix();
        for (int r = 0; r < n_active_; ++r) {
          const int i = active_[ix(r)];
          rhs_[ix(r)] = Scalar(side_[ix(i)] * sp) * w_columns_[ix(target)](i);
        }
        if (!cholesky_solve(n_active_, Scalar(0))) return SolveStatus::kNumericalTrouble;
      }
      Scalar schur = w_columns_[ix(target)](target);
      for (int r = 0; r < n_active_; ++r) {
        const int i = active_[ix(r)];
        rhs_[ix(r)] = -rhs_[ix(r)];
        schur += Scalar(side_[ix(i)] * sp) * w_columns_[ix(i)](target) * rhs_[ix(r)];
      }
      const Scalar viol = Scalar(sp) * (a_(target) - bound(target, sp));
      const Scalar mu_p = Scalar(sp) * y_(target);
      Scalar t_full = (schur > tolerance_ * tolerance_ * w_columns_[ix(target)](target)) ? viol / schur : huge;
      Scalar t = t_full;
      int blocking = -1;
      bool block_saturates = false;
      for (int r = 0; r < n_active_; ++r) {
        const int i = active_[ix(r)];
        const Scalar mu = Scalar(side_[ix(i)]) * y_(i);
        const Scalar d = rhs_[ix(r)];
        if (d < Scalar(0) && -mu / d < t) {
          t = -mu / d;
          blocking = r;
          block_saturates = false;
        } else if (is_soft(i) && d > Scalar(0) && (penalty_scaled_ - mu) / d < t) {
          t = (penalty_scaled_ - mu) / d;
          blocking = r;
          block_saturates = true;
        }
      }
      bool target_saturates = false;
      if (is_soft(target) && penalty_scaled_ - mu_p < t) {
        t = penalty_scaled_ - mu_p;
        target_saturates = true;
        blocking = -1;
      }
      if (!(t < huge)) return SolveStatus::kNumericalTrouble;  // hard rows infeasible: cannot happen
      if (t < Scalar(0)) t = Scalar(0);
      for (int r = 0; r < n_active_; ++r) {
        const int i = active_[ix(r)];
        move_dual(i, Scalar(side_[ix(i)]) * t * rhs_[ix(r)]);
      }
      move_dual(target, Scalar(sp) * t);
      if (!a_.allFinite()) return SolveStatus::kNumericalTrouble;
      if (target_saturates) {
        role_[ix(target)] = kRoleSaturated;
        target = -1;
      } else if (blocking >= 0) {
        const int j = active_[ix(blocking)];
        role_[ix(j)] = block_saturates ? kRoleSaturated : kRoleFree;
        if (!block_saturates) y_(j) = Scalar(0);
        compact_active();
      } else {
        role_[ix(target)] = kRoleActive;
        active_[ix(n_active_++)] = target;
        target = -1;
      }
    }
    compute_residuals();
    return SolveStatus::kIterationCap;
  }

  void compute_residuals() {
    Scalar primal = Scalar(0);
    Scalar dual = Scalar(0);
    for (int i = 0; i < kRows; ++i) {
      signed char side;
      const Scalar v = violation(i, &side);
      if (!is_soft(i)) primal = std::fmax(primal, v);
      const Scalar mu = Scalar(side_[ix(i)]) * y_(i);
      if (y_(i) != Scalar(0)) {
        dual = std::fmax(dual, -mu);
        if (is_soft(i)) dual = std::fmax(dual, mu - penalty_scaled_);
      }
    }
    solution_.primal_residual = primal;
    solution_.dual_residual = dual;
  }

  // Sequential clamping onto {box} x {rate from u_prev}; never empty because u_prev is within dP of the box.
  void project_inputs(const model::InputVector<Scalar>& u_prev) {
    model::InputVector<Scalar> last = u_prev;
    for (int k = 0; k < T; ++k) {
      for (int i = 0; i < kNu; ++i) {
        const Scalar lo = std::fmax(p_min_, last(i) - dp_max_);
        const Scalar hi = std::fmin(p_max_, last(i) + dp_max_);
        Scalar v = solution_.inputs(i, k);
        v = std::isfinite(v) ? v : last(i);
        v = v < lo ? lo : (v > hi ? hi : v);
        solution_.inputs(i, k) = v;
        last(i) = v;
      }
    }
  }

  // Predicted trajectory and the cost of the (projected) inputs.
  void finish(const model::StateVector<Scalar>& x0, const model::InputVector<Scalar>& u_prev,
              const Vec& inputs_kPa, SolveStatus status) {
    for (int k = 0; k < T; ++k) solution_.inputs.col(k) = inputs_kPa.template segment<kNu>(kNu * k);
    project_inputs(u_prev);
    solution_.first_input = solution_.inputs.col(0);
    solution_.states.col(0) = x0;
    Scalar cost = Scalar(0);
    model::InputVector<Scalar> last = u_prev;
    for (int k = 0; k < T; ++k) {
      const model::StateVector<Scalar> x = ad_ * solution_.states.col(k) + bd_ * solution_.inputs.col(k);
      solution_.states.col(k + 1) = x;
      cost += stage_cost(k, solution_.states.col(k + 1), solution_.inputs.col(k), last);
      last = solution_.inputs.col(k);
    }
    solution_.objective = cost;
    solution_.status = status;
  }

  // Cost of stage k + 1 (state x[k+1] reached by input u[k]) against the stored reference.
  Scalar stage_cost(int k, const model::StateVector<Scalar>& x, const model::InputVector<Scalar>& u,
                    const model::InputVector<Scalar>& u_last) const {
    model::StateVector<Scalar> e = x;
    e(model::kTheta) -= reference_(0, k);
    e(model::kP0) -= reference_(1, k);
    e(model::kP1) -= reference_(2, k);
    Scalar cost = stage_weight_.col(k).dot(e.cwiseProduct(e));
    const Scalar theta = x(model::kTheta);
    if (theta > theta_max_) cost += penalty_ * (theta - theta_max_);
    if (theta < theta_min_) cost += penalty_ * (theta_min_ - theta);
    cost += input_rate_weight_ * (u - u_last).squaredNorm();
    return cost;
  }

  const Solution& hold(const model::StateVector<Scalar>& x0, const model::InputVector<Scalar>& u_prev,
                       SolveStatus status) {
    Vec held;
    for (int k = 0; k < T; ++k) held.template segment<kNu>(kNu * k) = u_prev;
    solution_.objective = Scalar(0);
    if (x0.allFinite() && configured_) {
      finish(x0, u_prev, held, status);
    } else {
      for (int k = 0; k < T; ++k) solution_.inputs.col(k) = u_prev;
      if (configured_) project_inputs(u_prev);
      solution_.first_input = solution_.inputs.col(0);
      solution_.states.setZero();
      solution_.status = status;
    }
    return solution_;
  }

  // Configuration (fixed after configure()).
  Eigen::Matrix<Scalar, kN, kN> hessian_inverse_;
  Eigen::Matrix<Scalar, T, kN> angle_map_;
  std::array<RowVec, kRows> w_columns_;   // W = A H^-1 A', by columns (too large for one Eigen object)
  model::StateMatrix<Scalar> ad_;
  model::InputMatrix<Scalar> bd_;
  Eigen::Matrix<Scalar, kNx, T> stage_weight_;
  Scalar pressure_scale_ = Scalar(1), gradient_scale_ = Scalar(1), penalty_ = Scalar(0),
         penalty_scaled_ = Scalar(0), input_rate_weight_ = Scalar(0), tolerance_ = Scalar(1e-4f),
         regularization_ = Scalar(1e-7f);
  Scalar p_min_ = Scalar(0), p_max_ = Scalar(0), dp_max_ = Scalar(0), theta_min_ = Scalar(0), theta_max_ = Scalar(0);
  int max_iterations_ = 1;
  bool warm_start_enabled_ = true;
  bool configured_ = false;
  bool has_warm_start_ = false;

  // Per-solve data and iterates.
  Eigen::Matrix<Scalar, 3, T> reference_;   // theta_goal, P_T0, P_T1 per stage
  Eigen::Matrix<Scalar, T, 1> theta_free_;
  Eigen::Matrix<Scalar, kNx, T> error_free_;
  Vec gradient_, u_free_, u_, work_;
  RowVec lower_, upper_, a_free_, a_, y_;
  std::array<signed char, kRows> role_{};
  std::array<signed char, kRows> side_{};   // +1: upper bound, -1: lower bound (of active/saturated rows)
  std::array<int, kRows> active_{};         // the equality rows E, in the order they entered
  int n_active_ = 0;
  std::array<Scalar, kRows> rhs_{};
  std::array<bool, kRows> dropped_{};
  std::array<Scalar, kRows * kRows> kkt_{};
  Solution solution_;
};

// The solver as the controller uses it: inputs and outputs in Scalar, the active-set linear algebra in Work.
// Work = double by default: W = A H^-1 A' is ill-conditioned (the Hessian's eigenvalues span 3e4) and in
// float32 the dual active-set steps lose the 1e-3 objective accuracy on about half of the cold-started random
// instances (measured in tests/unit/mpc). On the Cortex-M4F, where double is emulated, MpcSolver<float, T, float>
// is the fast variant; its closed-loop tracking still matches the exact solver (see the benchmark JSON).
template <typename Scalar, int T = 20, typename Work = double>
class MpcSolver {
 public:
  using Solution = MpcSolution<Scalar, T>;

  ConfigStatus configure(const model::DiscreteModel<double>& m, const MpcWeights& w, const MpcLimits& l,
                         const MpcSettings& s) {
    return core_.configure(m, w, l, s);
  }

  const Solution& solve(const model::StateVector<Scalar>& x0, const model::InputVector<Scalar>& previous_input,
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
      return solution_;
    }
  }

  void reset_warm_start() { core_.reset_warm_start(); }
  void set_max_iterations(int n) { core_.set_max_iterations(n); }
  int max_iterations() const { return core_.max_iterations(); }
  bool configured() const { return core_.configured(); }

 private:
  MpcSolverCore<Work, T> core_;
  Solution solution_;
};

}  // namespace softjoint::control::mpc
