#pragma once
// The joint MPC solver: the condensed QP in the 2T inputs, solved exactly by the Goldfarb-Idnani dual active-set
// method with the factor of the active set updated in place, warm-started from the previous solution's active
// set shifted by one stage, in fixed memory (about 15 KB for float, T = 20; no W matrix is stored).
//
// Why this shape (measured; see benchmarks/ and the report in README):
// - Condensed: 2 inputs x T stages leaves 2T = 40 variables. The constraint rows A = [I; D; G] stack the input
//   box, the first differences D (the rate limit, which couples consecutive inputs) and the input-to-angle map
//   G (lower block-Toeplitz: T numbers per input describe it). configure() stores H^-1 (packed), M = G H^-1 and
//   N = G H^-1 G' (packed); any entry of the dual matrix W = A H^-1 A' is then one or a few table reads, so the
//   100 x 100 W is never formed. A solve is: the gradient by an O(T) adjoint recursion, u_free = -H^-1 q,
//   then dual steps, each a triangular solve with the Cholesky factor of W restricted to the active rows, which
//   grows by one row per added constraint and shrinks by Givens rotations when one leaves (O(n^2) per step, no
//   refactorization). An ADMM on the same splitting was tried first and abandoned: the Hessian's eigenvalues
//   span 3e4 (the inputs of the last stages barely matter within 67 ms), and ADMM needed hundreds of iterations
//   warm-started, thousands cold, for 1e-3 in the objective.
// - Exact: the soft angle rows are the exact L1 penalty in dual form, multipliers in [0, penalty]; rows at the
//   penalty are "saturated" (fixed multiplier, limit violated). Both bounds of the multipliers are handled by
//   the same monotone dual steps (a saturated row that stops being violated is lowered from the penalty), so
//   the method terminates: every full step raises the dual objective.
// - Scaled: pressures in units of (P_max - P_min)/2 and the cost divided by the largest Hessian diagonal. In
//   kPa the Hessian spans Q ~ 5e3 / rad^2 against S ~ 0.05 / kPa^2 (five decades); scaled, its diagonal is
//   within two decades.
// - Hard guarantee at any iteration count: the final inputs are projected onto {box} x {rate} by sequential
//   clamping of each stage into [max(P_min, u[k-1] - dP), min(P_max, u[k-1] + dP)], which is never empty once
//   u[-1] lies within dP of the box. A P_D[-1] further outside is first clamped to [P_min - dP, P_max + dP]:
//   the pressure box then wins over the rate limit for the first step, and the solution says so.
//
// Usage:
//   MpcSolver<float, 20, float> mpc;   // keep it static, not on a task stack
//   if (mpc.configure(discrete_model, weights, limits, settings) != ConfigStatus::kOk) ...
//   const auto& sol = mpc.solve(x0, last_applied_input, constant_reference<float, 20>(goal, pt0, pt1));
//   apply(sol.first_input);

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>

#include "softjoint/control/mpc/mpc_types.hpp"
#include "softjoint/model/joint_model.hpp"

namespace softjoint::control::mpc {

// Diagonal state weight of stage k (1..T), in the state order [thetadot, theta, P_0, P_1].
inline model::StateVector<double> stage_state_weight(const MpcWeights& w, int k, int horizon) {
  model::StateVector<double> q;
  q(model::kThetaDot) = w.velocity_per_rad2_s2;
  q(model::kTheta) = w.angle_per_rad2;
  q(model::kP0) = w.pressure_per_kPa2;
  q(model::kP1) = w.pressure_per_kPa2;
  if (k == horizon) {
    q(model::kThetaDot) += w.terminal_velocity_per_rad2_s2;
    q(model::kTheta) += w.terminal_angle_per_rad2;
    q(model::kP0) += w.terminal_pressure_per_kPa2;
    q(model::kP1) += w.terminal_pressure_per_kPa2;
  }
  return q;
}

template <typename Scalar>
constexpr double default_tolerance() {
  return sizeof(Scalar) >= sizeof(double) ? 1e-9 : 1e-4;
}
inline constexpr int kRefinementPasses = 2;
inline constexpr int kRefineEverySteps = 10;
template <typename Scalar>
constexpr double default_dependent_pivot() {
  return sizeof(Scalar) >= sizeof(double) ? 1e-12 : 1e-6;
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
  static constexpr int kPacked = kN * (kN + 1) / 2;
  using Vec = Eigen::Matrix<Scalar, kN, 1>;
  using RowVec = Eigen::Matrix<Scalar, kRows, 1>;
  using Solution = MpcSolution<Scalar, T>;

  // Validates everything, condenses the problem and precomputes H^-1, G H^-1 and G H^-1 G' in place, in Scalar.
  // Not real-time: call it at start-up and when the model, weights, limits or dt change. Needs about 2 KB of
  // stack (the impulse responses in double). On failure the solver stays (or becomes) unconfigured and solve()
  // holds the previous input.
  ConfigStatus configure(const model::DiscreteModel<double>& m, const MpcWeights& w, const MpcLimits& l,
                         const MpcSettings& s) {
    configured_ = false;
    has_warm_start_ = false;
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
      reference_(0, k) = reference[ix(k)].theta_goal_rad;
      reference_(1, k) = reference[ix(k)].pressure_target0_kPa;
      reference_(2, k) = reference[ix(k)].pressure_target1_kPa;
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
      if (!solve_equality_set()) status = SolveStatus::kNumericalTrouble;
    } else {
      start_cold();
    }
    if (status != SolveStatus::kNumericalTrouble) status = iterate();
    if (status == SolveStatus::kNumericalTrouble) {
      has_warm_start_ = false;
      return hold(x0, u_prev, status);
    }
    has_warm_start_ = true;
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
  // is violated (or just met) and the multiplier sits at the L1 penalty.
  enum : signed char { kRoleFree = 0, kRoleActive = 1, kRoleSaturated = 2 };

  static size_t ix(int i) { return static_cast<size_t>(i); }
  static size_t packed(int r, int c) { return static_cast<size_t>(r * (r + 1) / 2 + c); }  // r >= c
  static bool is_soft(int row) { return row >= 2 * kN; }

  Scalar hinv(int r, int c) const { return r >= c ? hinv_[packed(r, c)] : hinv_[packed(c, r)]; }
  // G(k, col): the effect of scaled input col on theta at stage k + 1 (zero for inputs after stage k).
  Scalar angle_entry(int k, int col) const {
    const int lag = kNu * k - (col - col % kNu);
    return lag < 0 ? Scalar(0) : angle_impulse_[ix(lag + col % kNu)];
  }
  Scalar angle_gram(int k1, int k2) const {
    return k1 >= k2 ? angle_gram_[ix(k1 * (k1 + 1) / 2 + k2)] : angle_gram_[ix(k2 * (k2 + 1) / 2 + k1)];
  }

  // Cholesky factor of the packed matrix in hinv_, then its inverse, both in place (Scalar precision). The
  // inverse H^-1 = L^-T L^-1 is written row by row from the top, each row's diagonal last: row r of the result
  // reads only rows >= r of L^-1 and its own diagonal, which are still intact at that point.
  bool invert_packed_in_place() {
    for (int j = 0; j < kN; ++j) {
      Scalar d = hinv_[packed(j, j)];
      for (int k = 0; k < j; ++k) d -= hinv_[packed(j, k)] * hinv_[packed(j, k)];
      if (!(d > Scalar(0))) return false;
      const Scalar root = std::sqrt(d);
      hinv_[packed(j, j)] = root;
      for (int i = j + 1; i < kN; ++i) {
        Scalar v = hinv_[packed(i, j)];
        for (int k = 0; k < j; ++k) v -= hinv_[packed(i, k)] * hinv_[packed(j, k)];
        hinv_[packed(i, j)] = v / root;
      }
    }
    // L^-1 by columns; element (i, j) needs L(i, k >= j) (columns not processed yet) and L^-1(k < i, j).
    for (int j = 0; j < kN; ++j) {
      const Scalar djj = Scalar(1) / hinv_[packed(j, j)];
      hinv_[packed(j, j)] = djj;
      for (int i = j + 1; i < kN; ++i) {
        Scalar v = hinv_[packed(i, j)] * djj;
        for (int k = j + 1; k < i; ++k) v += hinv_[packed(i, k)] * hinv_[packed(k, j)];
        hinv_[packed(i, j)] = -v / hinv_[packed(i, i)];
      }
    }
    for (int r = 0; r < kN; ++r) {
      for (int c = 0; c <= r; ++c) {
        Scalar v = Scalar(0);
        for (int k = r; k < kN; ++k) v += hinv_[packed(k, r)] * hinv_[packed(k, c)];
        hinv_[packed(r, c)] = v;
      }
    }
    return true;
  }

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
    x0_ = x0;
    u_prev_ = u_prev;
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
    multiply_hinv(gradient_, &u_free_);
    u_free_ = -u_free_;
  }

  // The empty active set: u = u_free.
  void start_cold() {
    role_.fill(kRoleFree);
    n_active_ = 0;
    y_.setZero();
    u_ = u_free_;
    multiply_a(u_, &a_);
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
    // The repeated last stage can push the count past kN (a full set plus a copy): at most kN rows can be
    // independent, the rest start free.
    n_active_ = 0;
    for (int i = 0; i < kRows; ++i) {
      if (role_[ix(i)] != kRoleActive) continue;
      if (n_active_ < kN) {
        active_[ix(n_active_++)] = i;
      } else {
        role_[ix(i)] = kRoleFree;
        y_(i) = Scalar(0);
      }
    }
  }

  // out = A v = [v; D v; G v]
  void multiply_a(const Vec& v, RowVec* out) const {
    out->template head<kN>() = v;
    auto d = out->template segment<kN>(kN);
    d.template head<kNu>() = v.template head<kNu>();
    d.template tail<kN - kNu>() = v.template tail<kN - kNu>() - v.template head<kN - kNu>();
    for (int k = 0; k < T; ++k) (*out)(2 * kN + k) = angle_row_dot(k, v);
  }

  // G row k times v: sum_{j <= k} g_{k-j}' v[j] (the Toeplitz structure, no table of G).
  Scalar angle_row_dot(int k, const Vec& v) const {
    Scalar theta = Scalar(0);
    const Scalar* g = angle_impulse_.data();
    for (int j = 0; j <= k; ++j) {
      const int lag = kNu * (k - j);
      for (int c = 0; c < kNu; ++c) theta += g[lag + c] * v(kNu * j + c);
    }
    return theta;
  }

  // out = H^-1 x (packed symmetric, one pass over the triangle).
  void multiply_hinv(const Vec& x, Vec* out) const {
    out->setZero();
    const Scalar* h = hinv_.data();
    for (int r = 0; r < kN; ++r) {
      const Scalar xr = x(r);
      Scalar acc = Scalar(0);
      for (int c = 0; c < r; ++c, ++h) {
        acc += *h * x(c);
        (*out)(c) += *h * xr;
      }
      (*out)(r) += acc + *h * xr;
      ++h;
    }
  }

  // Element p of h_j = H^-1 a_j (a_j' the constraint row j): the change of the scaled inputs per unit of -y_j.
  Scalar h_entry(int j, int p) const {
    if (j < kN) return hinv(p, j);
    if (j < 2 * kN) {
      const int q = j - kN;
      return q >= kNu ? hinv(p, q) - hinv(p, q - kNu) : hinv(p, q);
    }
    return angle_hinv_[ix((j - 2 * kN) * kN + p)];
  }
  // W(i, j) = a_i' H^-1 a_j from the tables, O(1).
  Scalar w_entry(int i, int j) const {
    if (is_soft(i) && is_soft(j)) return angle_gram(i - 2 * kN, j - 2 * kN);
    if (is_soft(i)) return w_entry(j, i);
    if (i < kN) return h_entry(j, i);
    const int p = i - kN;
    return p >= kNu ? h_entry(j, p) - h_entry(j, p - kNu) : h_entry(j, p);
  }
  // u -= H^-1 A' dy for the rows active_[0..n) with the changes dual_change_[0..n): column by column when few
  // columns of H^-1 are involved, else as one product with the sparse A' dy (measured on the M4F: one column
  // costs about 280 instructions, the product about 6500).
  void apply_dual_change(int n) {
    int columns = 0;
    for (int r = 0; r < n; ++r) {
      const int i = active_[ix(r)];
      columns += (i >= kN + kNu && i < 2 * kN) ? 2 : 1;
    }
    if (columns <= kN / 2) {
      for (int r = 0; r < n; ++r) add_h(active_[ix(r)], -dual_change_[ix(r)], &u_);
      return;
    }
    residual_.setZero();
    for (int r = 0; r < n; ++r) add_a_row(active_[ix(r)], dual_change_[ix(r)], &residual_);
    multiply_hinv(residual_, &step_);
    u_ -= step_;
  }

  // v += coef a_i (row i of A, as a vector in input space).
  void add_a_row(int i, Scalar coef, Vec* v) const {
    if (i < kN) {
      (*v)(i) += coef;
    } else if (i < 2 * kN) {
      const int p = i - kN;
      (*v)(p) += coef;
      if (p >= kNu) (*v)(p - kNu) -= coef;
    } else {
      const int k = i - 2 * kN;
      for (int j = 0; j <= k; ++j) {
        const int lag = kNu * (k - j);
        for (int c = 0; c < kNu; ++c) (*v)(kNu * j + c) += coef * angle_impulse_[ix(lag + c)];
      }
    }
  }

  // v += coef h_j
  void add_h(int j, Scalar coef, Vec* v) const {
    auto add_column = [&](int q, Scalar f) {  // row q's part is contiguous, the rest strides down column q
      const Scalar* row = &hinv_[packed(q, 0)];
      for (int p = 0; p < q; ++p) (*v)(p) += f * row[p];
      size_t at = packed(q, q);
      for (int p = q; p < kN; at += ix(p + 1), ++p) (*v)(p) += f * hinv_[at];
    };
    if (j < kN) {
      add_column(j, coef);
    } else if (j < 2 * kN) {
      const int q = j - kN;
      add_column(q, coef);
      if (q >= kNu) add_column(q - kNu, -coef);
    } else {
      const Scalar* row = &angle_hinv_[ix((j - 2 * kN) * kN)];
      for (int p = 0; p < kN; ++p) (*v)(p) += coef * row[p];
    }
  }

  Scalar bound(int i, signed char side) const { return side > 0 ? upper_(i) : lower_(i); }
  // s_i (a_i - b_i) on the row's recorded side: > 0 violated, 0 on the bound, < 0 inside.
  Scalar signed_gap(int i) const { return Scalar(side_[ix(i)]) * (a_(i) - bound(i, side_[ix(i)])); }
  // Violation of row i on its worse side (> 0: violated), and that side.
  Scalar violation(int i, signed char* side) const {
    const Scalar over = a_(i) - upper_(i);
    const Scalar under = lower_(i) - a_(i);
    *side = static_cast<signed char>(over >= under ? 1 : -1);
    return over >= under ? over : under;
  }
  // W~(i, j) = s_i s_j W(i, j): the matrix of the equality set with the sides applied.
  Scalar signed_w(int i, int j, signed char sj) const { return Scalar(side_[ix(i)] * sj) * w_entry(i, j); }

  // u = u_free - H^-1 A' y and a = A u, from scratch.
  void primal_from_dual() {
    u_ = u_free_;
    for (int i = 0; i < kRows; ++i) {
      if (y_(i) != Scalar(0)) add_h(i, -y_(i), &u_);
    }
    multiply_a(u_, &a_);
  }

  // --- The factor L L' = W~_EE of the equality set, packed by rows, kept up to date as rows enter and leave.
  Scalar& l_at(int r, int c) { return factor_[packed(r, c)]; }
  // z = L^-1 (W~_E,target) for a candidate row with side s; returns W~_pp - z'z (the Schur complement).
  Scalar forward_column(int target, signed char s) {
    for (int r = 0; r < n_active_; ++r) {
      const int i = active_[ix(r)];
      const Scalar* row = &factor_[packed(r, 0)];
      Scalar v = signed_w(i, target, s);
      for (int k = 0; k < r; ++k) v -= row[k] * z_[ix(k)];
      z_[ix(r)] = v / row[r];
    }
    Scalar schur = w_entry(target, target);
    for (int r = 0; r < n_active_; ++r) schur -= z_[ix(r)] * z_[ix(r)];
    return schur;
  }
  // x = L^-T x, in place on the first n_active_ entries of *x.
  void backward(std::array<Scalar, kN>* x) {
    for (int r = n_active_ - 1; r >= 0; --r) {
      Scalar v = (*x)[ix(r)];
      size_t at = packed(r + 1, r);  // down column r: the offset grows by the row length
      for (int k = r + 1; k < n_active_; at += ix(k + 1), ++k) v -= factor_[at] * (*x)[ix(k)];
      (*x)[ix(r)] = v / factor_[packed(r, r)];
    }
  }
  void forward(std::array<Scalar, kN>* x) {
    for (int r = 0; r < n_active_; ++r) {
      const Scalar* row = &factor_[packed(r, 0)];
      Scalar v = (*x)[ix(r)];
      for (int k = 0; k < r; ++k) v -= row[k] * (*x)[ix(k)];
      (*x)[ix(r)] = v / row[r];
    }
  }
  // A row whose Schur complement is below dependent_pivot_ of its diagonal depends (numerically) on the set.
  bool independent(int target, Scalar schur) const {
    return n_active_ < kN && schur > dependent_pivot_ * w_entry(target, target);
  }
  // Appends `row` with the z_ and Schur complement just computed by forward_column().
  void append_row(int row, Scalar schur) {
    for (int k = 0; k < n_active_; ++k) l_at(n_active_, k) = z_[ix(k)];
    l_at(n_active_, n_active_) = std::sqrt(schur);
    active_[ix(n_active_++)] = row;
    role_[ix(row)] = kRoleActive;
  }
  // Removes entry r of the equality set: the rows below move up one and Givens rotations on columns (k, k+1)
  // restore the triangle (the factor of the set without that row), O(n^2).
  void remove_row(int r) {
    for (int k = r; k + 1 < n_active_; ++k) {
      // Row k + 1 (old numbering) carries the extra entry at column k + 1; rotate it into column k.
      const Scalar a = l_at(k + 1, k);
      const Scalar b = l_at(k + 1, k + 1);
      const Scalar norm = std::sqrt(a * a + b * b);
      const Scalar cs = a / norm;
      const Scalar sn = b / norm;
      for (int i = k + 1; i < n_active_; ++i) {
        Scalar* row = &factor_[packed(i, 0)];
        const Scalar x = row[k];
        const Scalar z = row[k + 1];
        row[k] = cs * x + sn * z;
        row[k + 1] = -sn * x + cs * z;
      }
    }
    // Old row i (> r) now lives in columns 0..i-1: it becomes row i - 1.
    for (int i = r + 1; i < n_active_; ++i) {
      Scalar* to = &factor_[packed(i - 1, 0)];
      const Scalar* from = &factor_[packed(i, 0)];
      for (int c = 0; c < i; ++c) to[c] = from[c];
      active_[ix(i - 1)] = active_[ix(i)];
    }
    --n_active_;  // the new diagonals are the rotations' norms: positive
  }
  // Re-factors the equality set from scratch in its order, freeing rows that depend on the earlier ones.
  void refactor() {
    const int n = n_active_;
    n_active_ = 0;
    for (int r = 0; r < n; ++r) {
      const int row = active_[ix(r)];
      const Scalar schur = forward_column(row, side_[ix(row)]);
      if (independent(row, schur)) {
        append_row(row, schur);
      } else {
        role_[ix(row)] = kRoleFree;
        y_(row) = Scalar(0);
      }
    }
  }

  // Multipliers of the equality set E from scratch (a_E = b_E), given the saturated rows; drops rows whose
  // multiplier comes out with the wrong sign (most negative first) and saturates soft rows beyond the penalty,
  // until the set is dual feasible. The warm start (the shifted set of the previous solve) goes through here.
  bool solve_equality_set() {
    for (int i = 0; i < kRows; ++i) {
      if (role_[ix(i)] != kRoleSaturated) y_(i) = Scalar(0);
    }
    refactor();
    bool saturation_changed = true;
    for (int guard = 0; guard <= kRows; ++guard) {
      // a_ under the saturated rows' multipliers alone (the equality rows' still zero).
      if (saturation_changed) primal_from_dual();
      saturation_changed = false;
      if (n_active_ == 0) return a_.allFinite();
      for (int r = 0; r < n_active_; ++r) z_[ix(r)] = signed_gap(active_[ix(r)]);
      forward(&z_);
      backward(&z_);
      // The most negative multiplier's row leaves, then the rest are solved again (dropping every wrong-sign
      // row at once was measured: cheaper per loop, but it loses rows that belong and costs more dual steps).
      int worst = -1;
      Scalar worst_value = Scalar(0);
      for (int r = 0; r < n_active_; ++r) {
        if (!std::isfinite(z_[ix(r)])) return false;
        if (z_[ix(r)] < worst_value) {
          worst_value = z_[ix(r)];
          worst = r;
        }
      }
      if (worst >= 0) {
        role_[ix(active_[ix(worst)])] = kRoleFree;
        remove_row(worst);
        continue;
      }
      for (int r = n_active_ - 1; r >= 0; --r) {
        const int i = active_[ix(r)];
        if (is_soft(i) && z_[ix(r)] > penalty_scaled_) {
          role_[ix(i)] = kRoleSaturated;
          y_(i) = Scalar(side_[ix(i)]) * penalty_scaled_;
          remove_row(r);
          saturation_changed = true;
        }
      }
      if (saturation_changed) continue;
      for (int r = 0; r < n_active_; ++r) {
        const int i = active_[ix(r)];
        y_(i) = Scalar(side_[ix(i)]) * z_[ix(r)];
      }
      primal_from_dual();
      refine();
      return a_.allFinite();
    }
    return false;
  }

  // Iterative refinement of the KKT system of the current set (E active, saturated rows fixed) from its true
  // residuals: the stationarity residual grad f(u) + A'y is computed from the model (a forward simulation and
  // an adjoint pass), not as u - (u_free - H^-1 A'y). That difference cancels: u_free lies far outside the box
  // (the unconstrained optimum asks for thousands of kPa), so in float32 the iterate u carries an error of
  // 1e-7 |u_free|, about 1e-3 of the box, which one Newton step on the residuals removes.
  void refine() {
    for (int pass = 0; pass < kRefinementPasses; ++pass) {
      cost_gradient(u_, &residual_);
      add_a_transpose(y_, &residual_);
      // v = H^-1 r; the equality multipliers' correction solves W~ d_mu = r_E - S A_E v.
      multiply_hinv(residual_, &step_);
      for (int r = 0; r < n_active_; ++r) {
        const int i = active_[ix(r)];
        z_[ix(r)] = signed_gap(i) - Scalar(side_[ix(i)]) * row_dot(i, step_);
      }
      forward(&z_);
      backward(&z_);
      u_ -= step_;
      for (int r = 0; r < n_active_; ++r) {
        const int i = active_[ix(r)];
        dual_change_[ix(r)] = Scalar(side_[ix(i)]) * z_[ix(r)];
        y_(i) += dual_change_[ix(r)];
      }
      apply_dual_change(n_active_);
      multiply_a(u_, &a_);
    }
  }

  // The gradient of the scaled cost at the scaled inputs u: simulate, adjoint, input-rate term.
  void cost_gradient(const Vec& u, Vec* grad) {
    model::StateVector<Scalar> x = x0_;
    for (int k = 0; k < T; ++k) {
      x = ad_ * x + bd_ * (pressure_scale_ * u.template segment<kNu>(kNu * k));
      model::StateVector<Scalar> e = x;
      e(model::kTheta) -= reference_(0, k);
      e(model::kP0) -= reference_(1, k);
      e(model::kP1) -= reference_(2, k);
      error_free_.col(k) = stage_weight_.col(k).cwiseProduct(e);  // scratch: no longer the free response's
    }
    model::StateVector<Scalar> lambda = model::StateVector<Scalar>::Zero();
    for (int k = T - 1; k >= 0; --k) {
      lambda = error_free_.col(k) + ad_.transpose() * lambda;
      grad->template segment<kNu>(kNu * k) = (Scalar(2) * gradient_scale_) * (bd_.transpose() * lambda);
    }
    if (input_rate_weight_ > Scalar(0)) {
      const Scalar f = Scalar(2) * gradient_scale_ * input_rate_weight_;
      model::InputVector<Scalar> last = u_prev_;
      for (int k = 0; k < T; ++k) {
        const model::InputVector<Scalar> now = pressure_scale_ * u.template segment<kNu>(kNu * k);
        const model::InputVector<Scalar> diff = now - last;
        grad->template segment<kNu>(kNu * k) += f * diff;
        if (k > 0) grad->template segment<kNu>(kNu * (k - 1)) -= f * diff;
        last = now;
      }
    }
  }

  // a_i' v for constraint row i.
  Scalar row_dot(int i, const Vec& v) const {
    if (i < kN) return v(i);
    if (i < 2 * kN) {
      const int p = i - kN;
      return p >= kNu ? v(p) - v(p - kNu) : v(p);
    }
    return angle_row_dot(i - 2 * kN, v);
  }

  // out += A' w
  void add_a_transpose(const RowVec& w, Vec* out) const {
    *out += w.template head<kN>();
    const auto rate = w.template segment<kN>(kN);
    *out += rate;
    out->template head<kN - kNu>() -= rate.template tail<kN - kNu>();
    for (int j = 0; j < T; ++j) {
      for (int c = 0; c < kNu; ++c) {
        Scalar s = Scalar(0);
        const Scalar* g = &angle_impulse_[ix(c)];  // g_{k-j}, k = j..T-1
        for (int k = j; k < T; ++k, g += kNu) s += *g * w(2 * kN + k);
        (*out)(kNu * j + c) += s;
      }
    }
  }

  // The next row to bring to its bound: the most violated free row (the dual step raises its multiplier), or a
  // saturated soft row that is no longer violated (the step lowers its multiplier from the penalty). Returns
  // -1 when there is none beyond the tolerance.
  int pick_target(signed char* direction) {
    Scalar worst = tolerance_;
    int target = -1;
    for (int i = 0; i < kRows; ++i) {
      const signed char role = role_[ix(i)];
      if (role == kRoleActive) continue;
      if (role == kRoleSaturated) {
        const Scalar inside = -signed_gap(i);
        if (inside > worst) {
          worst = inside;
          target = i;
          *direction = -1;
        }
        continue;
      }
      signed char side;
      const Scalar v = violation(i, &side);
      if (v > worst) {
        worst = v;
        target = i;
        *direction = 1;
        side_[ix(i)] = side;
      }
    }
    // side_ of free rows is scratch: only the chosen target's side matters from here on.
    return target;
  }

  // Goldfarb-Idnani dual active-set steps on the box-constrained dual (multipliers >= 0, and <= the penalty on
  // the soft rows). Every full step raises the dual objective, partial steps only shrink the equality set, so
  // the method cannot cycle; a saturated row that stops being violated is brought back by the same kind of
  // step in the other direction. One step costs O(n^2 + n kN) with the factor updated in place.
  SolveStatus iterate() {
    const Scalar huge = std::numeric_limits<Scalar>::max();
    int steps = 0;
    int target = -1;
    signed char direction = 1;  // +1: raise the target's multiplier; -1: lower it (saturated soft row)
    bool fresh = true;          // u, a and y come from a solve from scratch (not from incremental steps)
    bool refactored = false;    // the factor was rebuilt for the current step
    while (true) {
      if (target < 0) {
        target = pick_target(&direction);
        if (target < 0) {
          if (!fresh) {
            // The incremental updates drift (visibly in float): refine the final set and look again.
            refine();
            if (!a_.allFinite()) return SolveStatus::kNumericalTrouble;
            fresh = true;
            continue;
          }
          compute_residuals();
          return SolveStatus::kSolved;
        }
      }
      if (steps >= max_iterations_) break;
      ++steps;
      fresh = false;
      solution_.iterations = steps;
      const signed char sp = side_[ix(target)];
      const Scalar schur = forward_column(target, sp);
      const bool adds = independent(target, schur);
      // Direction of the equality multipliers per unit of the target's: -L^-T z, times the step's direction.
      for (int r = 0; r < n_active_; ++r) dmu_[ix(r)] = z_[ix(r)];
      backward(&dmu_);
      const Scalar mu_p = Scalar(sp) * y_(target);
      const Scalar gap = Scalar(sp) * (a_(target) - bound(target, sp));  // > 0 raising, < 0 lowering
      // The distance to the bound; a target under way can have crossed it by rounding (then it enters at once).
      const Scalar distance = std::fmax(Scalar(direction) * gap, Scalar(0));
      Scalar t = adds ? distance / schur : huge;
      int blocking = -1;
      bool block_saturates = false;
      for (int r = 0; r < n_active_; ++r) {
        const int i = active_[ix(r)];
        const Scalar mu = Scalar(side_[ix(i)]) * y_(i);
        const Scalar d = -Scalar(direction) * dmu_[ix(r)];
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
      // The target's own multiplier limit: the penalty when raising a soft row, zero when lowering one.
      bool target_limit = false;
      const Scalar own = direction > 0 ? (is_soft(target) ? penalty_scaled_ - mu_p : huge) : mu_p;
      if (own < t) {
        t = own;
        target_limit = true;
        blocking = -1;
      }
      if (!(t < huge)) {
        // A dependent hard row with nothing to drop would mean infeasible hard constraints, which cannot
        // happen: the factor has lost accuracy over many in-place updates (seen in float32 on cold starts far
        // from the box). Re-factor the set from scratch once and retry the step.
        if (refactored) return SolveStatus::kNumericalTrouble;
        refactored = true;
        refactor();
        primal_from_dual();
        refine();
        if (y_(target) == Scalar(0)) target = -1;  // not under way: look again with the refined primal
        continue;
      }
      refactored = false;
      if (t < Scalar(0)) t = Scalar(0);
      // y += t (direction) [dmu_E; 1] with the sides; u -= H^-1 A' dy.
      for (int r = 0; r < n_active_; ++r) {
        const int i = active_[ix(r)];
        dual_change_[ix(r)] = Scalar(side_[ix(i)]) * (-Scalar(direction)) * t * dmu_[ix(r)];
        y_(i) += dual_change_[ix(r)];
      }
      const Scalar dyp = Scalar(sp) * Scalar(direction) * t;
      y_(target) += dyp;
      dual_change_[ix(n_active_)] = dyp;
      active_[ix(n_active_)] = target;  // one past the set: the list of changed rows, for the update only
      apply_dual_change(n_active_ + 1);
      multiply_a(u_, &a_);
      if (!a_.allFinite()) return SolveStatus::kNumericalTrouble;
      if (target_limit) {
        if (direction > 0) {
          role_[ix(target)] = kRoleSaturated;
          y_(target) = Scalar(sp) * penalty_scaled_;
        } else {
          role_[ix(target)] = kRoleFree;
          y_(target) = Scalar(0);
        }
        target = -1;
      } else if (blocking >= 0) {
        const int j = active_[ix(blocking)];
        role_[ix(j)] = block_saturates ? kRoleSaturated : kRoleFree;
        y_(j) = block_saturates ? Scalar(side_[ix(j)]) * penalty_scaled_ : Scalar(0);
        remove_row(blocking);
      } else {
        append_row(target, schur);
        target = -1;
      }
      // Long solves (cold starts far from the box) drift; a refinement every few steps keeps the primal honest.
      if (target < 0 && steps % kRefineEverySteps == 0) refine();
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

  // Configuration (fixed after configure()). About 7.5 KB for float, T = 20.
  std::array<Scalar, kPacked> hinv_{};             // H^-1, packed lower triangle by rows
  std::array<Scalar, kN> angle_impulse_{};         // G's Toeplitz generator: g_i (theta row of Ad^i Bd), scaled
  std::array<Scalar, T * kN> angle_hinv_{};        // M = G H^-1, by rows
  std::array<Scalar, T * (T + 1) / 2> angle_gram_{};  // N = G H^-1 G', packed lower triangle
  model::StateMatrix<Scalar> ad_;
  model::InputMatrix<Scalar> bd_;
  Eigen::Matrix<Scalar, kNx, T> stage_weight_;
  Scalar pressure_scale_ = Scalar(1), gradient_scale_ = Scalar(1), penalty_ = Scalar(0),
         penalty_scaled_ = Scalar(0), input_rate_weight_ = Scalar(0), tolerance_ = Scalar(1e-4f),
         dependent_pivot_ = Scalar(1e-6f);
  Scalar p_min_ = Scalar(0), p_max_ = Scalar(0), dp_max_ = Scalar(0), theta_min_ = Scalar(0), theta_max_ = Scalar(0);
  int max_iterations_ = 1;
  bool warm_start_enabled_ = true;
  bool configured_ = false;
  bool has_warm_start_ = false;

  // Per-solve data and iterates.
  Eigen::Matrix<Scalar, 3, T> reference_;   // theta_goal, P_T0, P_T1 per stage
  Eigen::Matrix<Scalar, T, 1> theta_free_;
  Eigen::Matrix<Scalar, kNx, T> error_free_;
  model::StateVector<Scalar> x0_;
  model::InputVector<Scalar> u_prev_;
  Vec gradient_, u_free_, u_, residual_, step_;
  RowVec lower_, upper_, a_, y_;
  std::array<signed char, kRows> role_{};
  std::array<signed char, kRows> side_{};   // +1: upper bound, -1: lower bound (of active/saturated rows)
  std::array<int, kN + 1> active_{};        // the equality rows E, in the order of the factor's rows (+1 scratch)
  int n_active_ = 0;
  std::array<Scalar, kPacked> factor_{};    // L, L L' = W~_EE, packed lower triangle by rows
  std::array<Scalar, kN> z_{};
  std::array<Scalar, kN> dmu_{};
  std::array<Scalar, kN + 1> dual_change_{};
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
  // The solution converted to Scalar; with Scalar == Work the core's own is returned and this takes no room.
  struct NoCopy {};
  std::conditional_t<std::is_same_v<Scalar, Work>, NoCopy, Solution> solution_;
};

}  // namespace softjoint::control::mpc
