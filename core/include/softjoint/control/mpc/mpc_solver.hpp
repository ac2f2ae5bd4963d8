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
//   100 x 100 W is never formed. A solve is: the free response; warm, the shifted active set solved by Newton
//   steps on its KKT system from the shifted iterate (gradient by simulation and an O(T) adjoint recursion);
//   cold, u_free = -H^-1 q; then dual steps, each a triangular solve with the Cholesky factor of W restricted to the active rows, which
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
// - Bounded work: every piece of work (a dual step, a refinement pass, the warm start's factorization) charges
//   its worst case in M4F-instruction units before it runs, as a function of the active set's size; the solve
//   stops when the next piece plus the finish would exceed MpcSettings::work_budget, and returns the better of
//   its iterate and the previous plan shifted by one stage (both projected). fw_mpc_icount checks that the
//   measured instructions stay below the units charged.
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
inline constexpr int kRefinementPasses = 2;  // at most, per refinement (see refine())
inline constexpr double kRefineAgain = 1.0;    // second pass when the first one's decrement exceeds this x cost
inline constexpr int kRefineEverySteps = 10;
inline constexpr double kSoftTolerance = 0.1;  // x tolerance, for the angle rows (see row_tolerance())
inline constexpr int kOnBoundsPasses = 5;       // at most, for a final set (RefineStop::kOnBounds)
inline constexpr double kOnBoundsFraction = 0.1;  // x tolerance: the final set's rows are on their bounds
inline constexpr double kDriftLimit = 10.0;   // x tolerance: an active row this far off its bound is re-solved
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
  // holds the previous input. Defined in mpc_solver_configure.hpp.
  ConfigStatus configure(const model::DiscreteModel<double>& m, const MpcWeights& w, const MpcLimits& l,
                         const MpcSettings& s);

  // One MPC step. x0: the measured (filtered) state; previous_input: P_D[-1], the input applied last;
  // reference: stages 1..T. Never allocates; the work is bounded by the work budget (and the step count by
  // max_iterations). The returned reference stays valid until the next call. Defined in mpc_solver_impl.hpp.
  const Solution& solve(const model::StateVector<Scalar>& x0, const model::InputVector<Scalar>& previous_input,
                        const Reference<Scalar, T>& reference);

  // Drops the warm start (e.g. after a mode change); the next solve starts from an empty active set.
  void reset_warm_start() {
    has_warm_start_ = false;
    previous_plan_valid_ = false;
  }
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

  // H^-1 from the packed H in hinv_, in place (configure() only; defined in mpc_solver_configure.hpp).
  bool invert_packed_in_place();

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

  // Per-solve data: the free response (inputs zero) and the bounds.
  void prepare(const model::StateVector<Scalar>& x0, const model::InputVector<Scalar>& u_prev) {
    x0_ = x0;
    u_prev_ = u_prev;
    simulate(Vec::Zero(), nullptr, &theta_free_);
    const Scalar inv_ps = Scalar(1) / pressure_scale_;
    lower_.template head<kN>().setConstant(p_min_ * inv_ps);
    upper_.template head<kN>().setConstant(p_max_ * inv_ps);
    lower_.template segment<kN>(kN).setConstant(-dp_max_ * inv_ps);
    upper_.template segment<kN>(kN).setConstant(dp_max_ * inv_ps);
    lower_.template segment<kNu>(kN) += u_prev * inv_ps;
    upper_.template segment<kNu>(kN) += u_prev * inv_ps;
    lower_.template tail<T>() = Eigen::Matrix<Scalar, T, 1>::Constant(theta_min_) - theta_free_;
    upper_.template tail<T>() = Eigen::Matrix<Scalar, T, 1>::Constant(theta_max_) - theta_free_;
  }

  // The empty active set: u = u_free = -H^-1 q, q the gradient at u = 0 (not refined yet: the solve refines
  // its final set).
  void start_cold() {
    role_.fill(kRoleFree);
    n_active_ = 0;
    y_.setZero();
    simulate(Vec::Zero(), &residual_, nullptr);
    multiply_hinv(residual_, &u_);
    u_ = -u_;
    multiply_a(u_, &a_);
  }

  // The previous active set (roles, sides, multipliers) and iterate, one stage later; the last stage repeats
  // the one before. The iterate is only the starting point of the Newton steps that solve the shifted set.
  void shift_active_set() {
    u_.template head<kN - kNu>() = u_.template tail<kN - kNu>().eval();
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

  // The shifted set solved: a Newton step on the KKT system of the equality set E (saturated rows fixed at the
  // penalty) from the shifted iterate, then the check of the multipliers: the most negative one's row leaves, a
  // soft row beyond the penalty saturates, one row at a time with the multipliers of the rest updated in O(n^2)
  // (drop_row), until the set is dual feasible; then the primal follows by one more Newton step. One Newton step
  // solves the set exactly (up to rounding) from any starting point, so a settled sample (the same set again,
  // the empty set included) costs one pass. kOutOfBudget: the budget ended it (the next solve starts from there).
  // kOutOfBudgetRefined: the same, after at least one Newton step (the iterate solves a set: it is a plan).
  enum class SetResult { kRefined, kTrouble, kOutOfBudget, kOutOfBudgetRefined };
  // exact: the passes of a final set (RefineStop::kOnBounds), for a re-solve of a drifted set.
  SetResult solve_equality_set(bool exact) {
    // The Newton step needs a = A u on the set's rows only (every pass ends with the whole of A u; a solve that
    // ends before the first pass does not use a): O(n) instead of the O(T^2) angle rows of multiply_a.
    for (int r = 0; r < n_active_; ++r) a_(active_[ix(r)]) = row_dot(active_[ix(r)], u_);
    if (!afford(work_refactor(n_active_) + work_refine_pass(n_active_))) return SetResult::kOutOfBudget;
    charge(work_refactor(n_active_));
    refactor();
    for (int guard = 0; guard <= kRows; ++guard) {
      if (!afford(work_refine_pass(n_active_))) return SetResult::kOutOfBudget;
      if (exact) {
        refine(kOnBoundsPasses, RefineStop::kOnBounds);
      } else {
        refine(refine_passes_affordable(), RefineStop::kAdaptive);
      }
      if (!a_.allFinite()) return SetResult::kTrouble;
      bool changed = false;
      while (n_active_ > 0) {
        // The most negative multiplier's row leaves (dropping every wrong-sign row at once was measured: it
        // loses rows that belong and costs more dual steps); else the soft row furthest beyond the penalty
        // saturates.
        int worst = -1;
        Scalar worst_value = Scalar(0);
        int over = -1;
        Scalar over_value = Scalar(0);
        for (int r = 0; r < n_active_; ++r) {
          const int i = active_[ix(r)];
          const Scalar mu = Scalar(side_[ix(i)]) * y_(i);
          if (!std::isfinite(mu)) return SetResult::kTrouble;
          if (mu < worst_value) {
            worst_value = mu;
            worst = r;
          }
          if (is_soft(i) && mu - penalty_scaled_ > over_value) {
            over_value = mu - penalty_scaled_;
            over = r;
          }
        }
        if (worst < 0 && over < 0) break;
        // This drop and the Newton step of the smaller set must fit. Without room for them, every row with a
        // wrong-sign multiplier leaves at once (release_wrong_rows): the next solve starts from the smaller
        // set, so a set too large for one budget shrinks instead of being shifted on unsolved for ever
        // (measured: table1 held at its old plan with all 40 box rows active, every solve out of budget).
        if (!afford(work_drop(n_active_) + work_refine_pass(n_active_ - 1))) {
          release_wrong_rows();
          return SetResult::kOutOfBudgetRefined;
        }
        charge(work_drop(n_active_));
        drop_row(worst >= 0 ? worst : over, worst < 0);
        changed = true;
      }
      if (!changed) return SetResult::kRefined;
    }
    return SetResult::kTrouble;  // the guard ran out: cannot happen (each pass drops or saturates a row)
  }

  // Out of room in the warm start: every row of the set with a negative multiplier becomes free, every soft row
  // beyond the penalty saturated, by their roles only (no factor update: the next solve re-factors its set from
  // the roles; this solve ends with the iterate of the set before). Charged in the pick that no longer follows,
  // which the budget always keeps (kWorkPick >= work_release(kN)).
  void release_wrong_rows() {
    charge(work_release(n_active_));
    int kept = 0;
    for (int r = 0; r < n_active_; ++r) {
      const int i = active_[ix(r)];
      const Scalar mu = Scalar(side_[ix(i)]) * y_(i);
      if (mu < Scalar(0)) {
        role_[ix(i)] = kRoleFree;
        y_(i) = Scalar(0);
      } else if (is_soft(i) && mu > penalty_scaled_) {
        role_[ix(i)] = kRoleSaturated;
        y_(i) = Scalar(side_[ix(i)]) * penalty_scaled_;
      } else {
        active_[ix(kept++)] = i;
      }
    }
    n_active_ = kept;  // the factor no longer matches: only a refactor may follow
  }

  // Entry r of the equality set leaves it (saturate: its multiplier is fixed at the penalty, else at zero), and
  // the multipliers of the rest move so that their rows stay on their bounds: with delta the change of the
  // leaving multiplier mu_i, W~_E'E' dmu_E' = -delta W~_E'i (E' the set without it). The primal is not updated:
  // the caller's next Newton step computes it from the multipliers.
  void drop_row(int r, bool saturate) {
    const int i = active_[ix(r)];
    const signed char si = side_[ix(i)];
    const Scalar fixed = saturate ? penalty_scaled_ : Scalar(0);
    const Scalar delta = Scalar(si) * y_(i) - fixed;
    role_[ix(i)] = saturate ? kRoleSaturated : kRoleFree;
    y_(i) = Scalar(si) * fixed;
    remove_row(r);
    (void)forward_column(i, si);  // z = L^-1 W~_E'i (the Schur complement is not needed)
    backward(&z_);
    for (int k = 0; k < n_active_; ++k) {
      const int j = active_[ix(k)];
      y_(j) += Scalar(side_[ix(j)]) * delta * z_[ix(k)];
    }
  }

  // Iterative refinement (Newton steps) of the KKT system of the current set (E active, saturated rows fixed)
  // from its true residuals: the stationarity residual grad f(u) + A'y is computed from the model (a forward
  // simulation and an adjoint pass), not as u - (u_free - H^-1 A'y). That difference cancels: u_free lies far
  // outside the box (the unconstrained optimum asks for thousands of kPa), so in float32 an iterate carries an
  // error of 1e-7 |u_free|, about 1e-3 of the box, which a step on the residuals removes. The step itself is
  // accurate to about cond(H) eps (~1e-3) of its size, so its objective error is ~1e-6 of its decrement
  // r' H^-1 r: with kAdaptive (the warm start's solve), a second pass follows only when that decrement exceeds
  // kRefineAgain times the cost before the step (a settled sample's step is tiny); a final set (kOnBounds) takes
  // passes until its rows are on their bounds (each pass divides their distance by about 10 with a sound
  // factor; one that does not halve it means the factor itself is off, which only a refactor repairs). Charges
  // its own work; the caller has checked that the first pass fits, every further pass is checked here.
  enum class RefineStop {
    kAdaptive,   // the warm start's: a second pass only after a large decrement
    kFixed,      // max_passes
    kOnBounds,   // until the active rows are on their bounds, or a pass no longer halves their distance
  };
  void refine(int max_passes, RefineStop stop) {
    Scalar drift = std::numeric_limits<Scalar>::max();
    for (int pass = 0; pass < max_passes; ++pass) {
      if (pass > 0 && !afford(work_refine_pass(n_active_))) break;  // the caller paid for the first pass only
      charge(work_refine_pass(n_active_));
      const Scalar cost_before = simulate(u_, &residual_, nullptr);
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
      const Scalar decrement = residual_.dot(step_);  // scaled cost units (before the multipliers' part)
      apply_dual_change(n_active_);
      multiply_a(u_, &a_);
      if (stop == RefineStop::kAdaptive && !(decrement > Scalar(kRefineAgain) * cost_before)) break;
      if (stop == RefineStop::kOnBounds) {
        const Scalar now = set_drift();
        if (!(now > Scalar(kOnBoundsFraction) * tolerance_) || !(now < Scalar(0.5) * drift)) break;
        drift = now;
      }
    }
  }

  // x[k+1] - reference in the weighted entries (theta, P_0, P_1); thetadot's reference is zero.
  model::StateVector<Scalar> stage_error(int k, const model::StateVector<Scalar>& x) const {
    model::StateVector<Scalar> e = x;
    e(model::kTheta) -= reference_(0, k);
    e(model::kP0) -= reference_(1, k);
    e(model::kP1) -= reference_(2, k);
    return e;
  }

  // The forward simulation from x0 under the scaled inputs u: the predicted angles (optional; at u = 0 the free
  // response) and, if grad is given, the gradient of the scaled cost: the weighted stage errors, the adjoint
  // recursion grad_j = 2 Bd' lambda_{j+1}, lambda_k = W_k e_k + Ad' lambda_{k+1}, and the input-rate term.
  // Returns the scaled quadratic state cost (with grad only; without the penalty and the input-rate term).
  Scalar simulate(const Vec& u, Vec* grad, Eigen::Matrix<Scalar, T, 1>* theta) {
    model::StateVector<Scalar> x = x0_;
    Scalar cost = Scalar(0);
    for (int k = 0; k < T; ++k) {
      x = ad_ * x + bd_ * (pressure_scale_ * u.template segment<kNu>(kNu * k));
      if (theta != nullptr) (*theta)(k) = x(model::kTheta);
      if (grad != nullptr) {
        const model::StateVector<Scalar> e = stage_error(k, x);
        weighted_error_.col(k) = stage_weight_.col(k).cwiseProduct(e);
        cost += e.dot(weighted_error_.col(k));
      }
    }
    if (grad == nullptr) return Scalar(0);
    model::StateVector<Scalar> lambda = model::StateVector<Scalar>::Zero();
    for (int k = T - 1; k >= 0; --k) {
      lambda = weighted_error_.col(k) + ad_.transpose() * lambda;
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
    return cost * (gradient_scale_ / pressure_scale_);  // cost / c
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
    // The angle rows by rows: most multipliers are zero (a settled sample has none).
    for (int k = 0; k < T; ++k) {
      if (w(2 * kN + k) != Scalar(0)) add_a_row(2 * kN + k, w(2 * kN + k), out);
    }
  }

  // A row to bring to its bound and the direction of its multiplier: +1 raise (a violated free row), -1 lower
  // (a saturated soft row that is no longer violated). row < 0: none.
  struct Target {
    int row = -1;
    signed char direction = 1;
  };
  // The step's direction for the target: the Schur complement of the target's row against the equality set
  // (> the dependent pivot: the row can enter) and the change of the equality multipliers per unit of the
  // target's, -L^-T z (in dmu_, before the sides and the direction).
  struct Direction {
    Scalar schur;
    bool adds;
  };
  // How far the step goes and what stops it: the target reaching its bound (enters the set), an equality
  // multiplier reaching zero or the penalty (blocking row leaves), or the target's own multiplier reaching the
  // penalty or zero. bounded == false: nothing stops it (a dependent row with nothing to drop).
  struct Step {
    Scalar t;
    int blocking = -1;           // index into active_, or -1
    bool block_saturates = false;
    bool target_limit = false;
    bool bounded = true;
  };

  // Pick a violated row: the most violated free row, or the saturated soft row furthest inside its limit.
  Target pick_target() {
    Target target;
    Scalar worst = Scalar(0);
    for (int i = 0; i < kRows; ++i) {
      const signed char role = role_[ix(i)];
      if (role == kRoleActive) continue;
      if (role == kRoleSaturated) {
        const Scalar inside = -signed_gap(i);
        if (inside > row_tolerance(i) && inside * stage_priority(i) > worst) {
          worst = inside * stage_priority(i);
          target.row = i;
          target.direction = -1;
        }
        continue;
      }
      signed char side;
      const Scalar v = violation(i, &side);
      if (v > row_tolerance(i) && v * stage_priority(i) > worst) {
        worst = v * stage_priority(i);
        target.row = i;
        target.direction = 1;
        side_[ix(i)] = side;
      }
    }
    // side_ of free rows is scratch: only the chosen target's side matters from here on.
    return target;
  }
  // The violation a row may keep at the end. Angle rows are in rad, where a violation costs far more than in
  // the pressure rows' scaled units: their multipliers run up to the penalty (hundreds, scaled) against O(1),
  // and at the common tolerance (1e-4 rad) solves ended with angle rows just above their limits, 4e-3 above
  // the optimum (measured on the random cold instances; at 1e-5 rad none is above 1e-3).
  Scalar row_tolerance(int i) const { return is_soft(i) ? Scalar(kSoftTolerance) * tolerance_ : tolerance_; }
  static Scalar stage_priority(int i) {
    const int stage = i < kN ? i / kNu : (i < 2 * kN ? (i - kN) / kNu : i - 2 * kN);
    return Scalar(1) + Scalar(2) * Scalar(T - 1 - stage) / Scalar(T - 1);
  }

  Direction step_direction(const Target& target) {
    const Scalar schur = forward_column(target.row, side_[ix(target.row)]);
    for (int r = 0; r < n_active_; ++r) dmu_[ix(r)] = z_[ix(r)];
    backward(&dmu_);
    return Direction{schur, independent(target.row, schur)};
  }

  // The ratio test: the largest step along the direction that keeps every multiplier within its bounds.
  Step ratio_test(const Target& target, const Direction& d) const {
    const Scalar huge = std::numeric_limits<Scalar>::max();
    const signed char sp = side_[ix(target.row)];
    const Scalar dir = Scalar(target.direction);
    const Scalar mu_p = Scalar(sp) * y_(target.row);
    const Scalar gap = Scalar(sp) * (a_(target.row) - bound(target.row, sp));  // > 0 raising, < 0 lowering
    // The distance to the bound; a target under way can have crossed it by rounding (then it enters at once).
    const Scalar distance = std::fmax(dir * gap, Scalar(0));
    Step s;
    s.t = d.adds ? distance / d.schur : huge;
    for (int r = 0; r < n_active_; ++r) {
      const int i = active_[ix(r)];
      const Scalar mu = Scalar(side_[ix(i)]) * y_(i);
      const Scalar dm = -dir * dmu_[ix(r)];
      if (dm < Scalar(0) && -mu / dm < s.t) {
        s.t = -mu / dm;
        s.blocking = r;
        s.block_saturates = false;
      } else if (is_soft(i) && dm > Scalar(0) && (penalty_scaled_ - mu) / dm < s.t) {
        s.t = (penalty_scaled_ - mu) / dm;
        s.blocking = r;
        s.block_saturates = true;
      }
    }
    // The target's own multiplier limit: the penalty when raising a soft row, zero when lowering one.
    const Scalar own = target.direction > 0 ? (is_soft(target.row) ? penalty_scaled_ - mu_p : huge) : mu_p;
    if (own < s.t) {
      s.t = own;
      s.target_limit = true;
      s.blocking = -1;
    }
    s.bounded = s.t < huge;
    if (s.t < Scalar(0)) s.t = Scalar(0);
    return s;
  }

  // y += t (direction) [dmu_E; 1] with the sides; u -= H^-1 A' dy; a = A u.
  void take_step(const Target& target, const Step& s) {
    const signed char sp = side_[ix(target.row)];
    const Scalar dir = Scalar(target.direction);
    for (int r = 0; r < n_active_; ++r) {
      const int i = active_[ix(r)];
      dual_change_[ix(r)] = Scalar(side_[ix(i)]) * (-dir) * s.t * dmu_[ix(r)];
      y_(i) += dual_change_[ix(r)];
    }
    const Scalar dyp = Scalar(sp) * dir * s.t;
    y_(target.row) += dyp;
    dual_change_[ix(n_active_)] = dyp;
    active_[ix(n_active_)] = target.row;  // one past the set: the list of changed rows, for the update only
    apply_dual_change(n_active_ + 1);
    multiply_a(u_, &a_);
  }

  // After the step: the target enters, saturates or leaves (done: no target under way), or a blocking row
  // leaves the set (the same target continues).
  Target update_active_set(const Target& target, const Direction& d, const Step& s) {
    const signed char sp = side_[ix(target.row)];
    if (s.target_limit) {
      const bool saturates = target.direction > 0;
      role_[ix(target.row)] = saturates ? kRoleSaturated : kRoleFree;
      y_(target.row) = saturates ? Scalar(sp) * penalty_scaled_ : Scalar(0);
      return Target{};
    }
    if (s.blocking >= 0) {
      const int j = active_[ix(s.blocking)];
      role_[ix(j)] = s.block_saturates ? kRoleSaturated : kRoleFree;
      y_(j) = s.block_saturates ? Scalar(side_[ix(j)]) * penalty_scaled_ : Scalar(0);
      remove_row(s.blocking);
      return target;
    }
    append_row(target.row, d.schur);
    return Target{};
  }

  // The incremental updates of the factor and of the iterate drift in float32 on long solves (cold starts
  // hundreds of box widths from the unconstrained optimum): an active row leaves its bound, a multiplier of the
  // refined final set has the wrong sign, or a step has nothing to bound it (a dependent hard row with nothing
  // to drop would mean infeasible hard constraints, which cannot happen). Left alone, the steps then cycle to
  // the cap or the iterate breaks down (measured: 13 of 494 random cold instances). The set is solved again
  // the way the warm start solves its shifted set (solve_equality_set: re-factored from scratch, refined,
  // wrong-sign rows dropped, all charged); a target under way keeps its multiplier and continues.
  enum class Recovery { kDone, kNoRoom, kTooMany, kOutOfBudget, kTrouble };
  // steps: the dual steps so far; a set is not re-solved twice without a step in between.
  Recovery resolve_set(Target* target, int steps) {
    if (steps == resolved_at_step_) return Recovery::kTooMany;
    if (!afford(work_refactor(n_active_) + work_refine_pass(n_active_))) return Recovery::kNoRoom;
    resolved_at_step_ = steps;
    const SetResult sr = solve_equality_set(true);
    switch (sr) {
      case SetResult::kRefined: break;
      case SetResult::kTrouble: return Recovery::kTrouble;
      case SetResult::kOutOfBudget:
      case SetResult::kOutOfBudgetRefined: return Recovery::kOutOfBudget;
    }
    if (target->row >= 0 && y_(target->row) == Scalar(0)) *target = Target{};  // not under way: pick again
    return Recovery::kDone;
  }
  // The largest distance of an active row from its bound (zero in exact arithmetic), the angle rows' scaled by
  // their tighter tolerance so that every row compares with tolerance_.
  Scalar set_drift() const {
    Scalar drift = Scalar(0);
    for (int r = 0; r < n_active_; ++r) {
      const int i = active_[ix(r)];
      drift = std::fmax(drift, std::fabs(signed_gap(i)) * (tolerance_ / row_tolerance(i)));
    }
    return drift;
  }
  // The refined final set solves the problem: its rows on their bounds, its multipliers of the right sign.
  bool set_solved() const {
    if (set_drift() > tolerance_) return false;
    for (int r = 0; r < n_active_; ++r) {
      const int i = active_[ix(r)];
      const Scalar mu = Scalar(side_[ix(i)]) * y_(i);
      if (mu < -tolerance_ || (is_soft(i) && mu > penalty_scaled_ + tolerance_)) return false;
    }
    return true;
  }

  // Goldfarb-Idnani dual active-set steps on the box-constrained dual (multipliers >= 0, and <= the penalty on
  // the soft rows). Every full step raises the dual objective, partial steps only shrink the equality set, so
  // the method cannot cycle in exact arithmetic; a saturated row that stops being violated is brought back by
  // the same kind of step in the other direction. Before each step its worst-case work, plus the final
  // refinement and the finish, must fit in the budget; a step that does not fit ends the solve
  // (budget_exhausted_). refined: u, a and y come from a refinement of the current set (not from incremental
  // steps).
  SolveStatus iterate(bool refined) {
    int steps = 0;
    Target target;
    while (true) {
      if (target.row < 0) {
        charge(kWorkPick);
        target = pick_target();
        if (target.row < 0) {
          if (refined) {
            if (set_solved()) break;
            // The final set is not solved after all: solve it again from scratch and look again.
            const Recovery r = resolve_set(&target, steps);
            if (r == Recovery::kDone) continue;
            if (r == Recovery::kTrouble) return SolveStatus::kNumericalTrouble;
            if (r != Recovery::kTooMany) budget_exhausted_ = true;
            compute_residuals();
            return SolveStatus::kIterationCap;
          }
          // The incremental updates drift (visibly in float): refine the final set and look again. Without
          // room for a pass the solve ends with the unrefined iterate (the better of it and the previous plan).
          if (!afford(work_refine_pass(n_active_))) {
            budget_exhausted_ = true;
            compute_residuals();
            return SolveStatus::kIterationCap;
          }
          refine(kOnBoundsPasses, RefineStop::kOnBounds);
          if (!a_.allFinite()) return SolveStatus::kNumericalTrouble;
          refined = true;
          continue;
        }
      }
      if (steps >= max_iterations_) {
        compute_residuals();
        return SolveStatus::kIterationCap;
      }
      // The step and the pick after it must fit. No refinement is reserved: an iterate one step closer to the
      // optimum is a better plan than an unrefined iterate one step further away (an exhausted solve does not
      // refine: it finishes early).
      if (!afford(work_step(n_active_) + kWorkPick)) {
        budget_exhausted_ = true;
        compute_residuals();
        return SolveStatus::kIterationCap;
      }
      charge(work_step(n_active_));
      ++steps;
      refined = false;
      solution_.iterations = steps;
      const Direction d = step_direction(target);
      const Step s = ratio_test(target, d);
      if (s.bounded) {
        take_step(target, s);
        if (!a_.allFinite()) return SolveStatus::kNumericalTrouble;
        target = update_active_set(target, d, s);
        // Long solves (cold starts far from the box) drift; a refinement every few steps keeps the primal
        // honest.
        if (target.row < 0 && steps % kRefineEverySteps == 0 &&
            afford(work_refine(n_active_) + kWorkPick + work_refine_pass(n_active_))) {
          refine(kRefinementPasses, RefineStop::kFixed);
          refined = true;
        }
        // Drift: refine the set (if it fits), and if that does not bring its rows back (the factor itself is
        // off) solve it again from scratch, at most once every kRefineEverySteps steps; else go on stepping.
        if (set_drift() <= Scalar(kDriftLimit) * tolerance_) continue;
        if (afford(work_refine_pass(n_active_) + kWorkPick)) {
          refine(kOnBoundsPasses, RefineStop::kOnBounds);
          refined = true;
          if (!a_.allFinite()) return SolveStatus::kNumericalTrouble;
          if (set_drift() <= Scalar(kDriftLimit) * tolerance_) continue;
        }
        if (steps - resolved_at_step_ < kRefineEverySteps) continue;
      }
      const Recovery r = resolve_set(&target, steps);
      if (r == Recovery::kDone) {
        refined = true;
        continue;
      }
      if (r == Recovery::kTrouble) return SolveStatus::kNumericalTrouble;
      if (s.bounded && r != Recovery::kOutOfBudget) continue;
      if (r == Recovery::kTooMany) return SolveStatus::kNumericalTrouble;
      budget_exhausted_ = true;
      compute_residuals();
      return SolveStatus::kIterationCap;
    }
    compute_residuals();
    return SolveStatus::kSolved;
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

  using Plan = Eigen::Matrix<Scalar, kNu, T>;
  using Trajectory = Eigen::Matrix<Scalar, kNx, T + 1>;

  // Projects a plan (kPa) onto {box} x {rate from u_prev} by sequential clamping (never empty because u_prev is
  // within dP of the box; non-finite entries hold the stage before) and returns its cost (internal units,
  // penalty included) with the predicted trajectory.
  Scalar project_and_cost(Plan* plan, Trajectory* states) const {
    model::InputVector<Scalar> last = u_prev_;
    for (int k = 0; k < T; ++k) {
      for (int i = 0; i < kNu; ++i) {
        const Scalar lo = std::fmax(p_min_, last(i) - dp_max_);
        const Scalar hi = std::fmin(p_max_, last(i) + dp_max_);
        Scalar v = (*plan)(i, k);
        v = std::isfinite(v) ? v : last(i);
        v = v < lo ? lo : (v > hi ? hi : v);
        (*plan)(i, k) = v;
        last(i) = v;
      }
    }
    states->col(0) = x0_;
    Scalar cost = Scalar(0);
    last = u_prev_;
    for (int k = 0; k < T; ++k) {
      const model::StateVector<Scalar> x = ad_ * states->col(k) + bd_ * plan->col(k);
      states->col(k + 1) = x;
      const model::StateVector<Scalar> e = stage_error(k, x);
      cost += stage_weight_.col(k).dot(e.cwiseProduct(e));
      const Scalar theta = x(model::kTheta);
      if (theta > theta_max_) cost += penalty_ * (theta - theta_max_);
      if (theta < theta_min_) cost += penalty_ * (theta_min_ - theta);
      cost += input_rate_weight_ * (plan->col(k) - last).squaredNorm();
      last = plan->col(k);
    }
    return cost;
  }

  // The solution from a plan (kPa): projected, its trajectory and cost.
  void finish(const Plan& plan, SolveStatus status) {
    solution_.inputs = plan;
    solution_.objective = project_and_cost(&solution_.inputs, &solution_.states);
    solution_.first_input = solution_.inputs.col(0);
    solution_.status = status;
  }

  // The current iterate as a plan (kPa).
  Plan iterate_plan() const {
    Plan p;
    for (int k = 0; k < T; ++k) p.col(k) = pressure_scale_ * u_.template segment<kNu>(kNu * k);
    return p;
  }

  // The previous solution one stage later, the last stage repeated (read before finish() overwrites it).
  Plan shifted_previous_plan() const {
    Plan p;
    p.template leftCols<T - 1>() = solution_.inputs.template rightCols<T - 1>();
    p.col(T - 1) = solution_.inputs.col(T - 1);
    return p;
  }

  // A solve ended early (budget or cap): the better of the iterate and the previous plan shifted, both projected
  // (iterate_usable false: the iterate is not a plan, e.g. a half-solved warm start; then the previous plan,
  // or the previous input held if there is none).
  void finish_early(bool iterate_usable) {
    Plan candidate;
    if (iterate_usable) {
      candidate = iterate_plan();
    } else if (!previous_plan_valid_) {
      for (int k = 0; k < T; ++k) candidate.col(k) = u_prev_;
    } else {
      candidate = shifted_previous_plan();
    }
    Trajectory states;
    Scalar cost = project_and_cost(&candidate, &states);
    bool previous = !iterate_usable && previous_plan_valid_;
    if (iterate_usable && previous_plan_valid_) {
      Plan other = shifted_previous_plan();
      Trajectory other_states;
      const Scalar other_cost = project_and_cost(&other, &other_states);
      if (other_cost < cost) {
        candidate = other;
        states = other_states;
        cost = other_cost;
        previous = true;
      }
    }
    solution_.inputs = candidate;
    solution_.states = states;
    solution_.objective = cost;
    solution_.first_input = candidate.col(0);
    solution_.status = SolveStatus::kIterationCap;
    solution_.used_previous_plan = previous;
  }

  const Solution& hold(const model::StateVector<Scalar>& x0, const model::InputVector<Scalar>& u_prev,
                       SolveStatus status) {
    Plan held;
    for (int k = 0; k < T; ++k) held.col(k) = u_prev;
    solution_.objective = Scalar(0);
    if (x0.allFinite() && configured_) {
      x0_ = x0;
      u_prev_ = u_prev;
      finish(held, status);
    } else {
      solution_.inputs = held;
      if (configured_) {
        u_prev_ = u_prev;
        Trajectory scratch;
        x0_.setZero();
        (void)project_and_cost(&solution_.inputs, &scratch);
      }
      solution_.first_input = solution_.inputs.col(0);
      solution_.states.setZero();
      solution_.status = status;
    }
    solution_.work = work_;
    return solution_;
  }

  // --- The work meter. Units: upper estimates of the Cortex-M4F instructions (-O2) of each piece of work, as
  // functions of n, the size of the equality set, and of the fixed sizes (kN = 40, T = 20). Fitted to the
  // measured instructions of about 1200 solves (fw_mpc_icount under QEMU -icount, per-phase counts), with
  // margins: a step costs ~5.4 k + 1.07 k n (the O(n) part is the primal update, a column of H^-1 per changed
  // multiplier; the O(n^2) triangular solves and Givens rotations are small at n <= 40), a refinement pass
  // ~15 k + 1.4 k n (two products with H^-1, the simulation and the adjoint). fw_mpc_icount prints the largest
  // ratio of measured instructions to charged units over all its solves; it must stay below 1, then the budget
  // bounds the instructions. The O(n) parts of a step and a pass stop growing like n beyond n ~ 10:
  // apply_dual_change switches from columns of H^-1 to one product with it (about 6.5 k) past kN / 2 columns
  // (charged 8 k + 400 n and 9 k + 500 n there; fw_mpc_icount measured the largest ratio at 0.947 with these,
  // 0.875 with the uncapped terms, which overcharged table1's large warm sets by up to 2x). A refactor does
  // cost about n^3 (charging 3/4 n^3 measured a ratio of 1.12).
  static constexpr int kWorkPrepare = 5000;    // free response, bounds, the warm start's shift and A u
  static constexpr int kWorkPick = 2500;       // one pass over the kRows rows
  static constexpr int kWorkColdStart = 16000;  // q by simulation and adjoint, H^-1 q, A u
  static constexpr int kWorkPlan = 7000;       // projection + simulation + cost of one plan
  static constexpr int kWorkTail = 2 * kWorkPlan + 4000;  // residuals; finish_early: two plans costed
  // A step includes the drift check (set_drift, 10 n).
  static constexpr int work_step(int n) { return 6000 + min_int(1100 * n, 8000 + 400 * n) + 4 * n * n + 10 * n; }
  static constexpr int work_refine_pass(int n) { return 20000 + min_int(1400 * n, 9000 + 500 * n) + 2 * n * n; }
  static constexpr int min_int(int a, int b) { return a < b ? a : b; }
  static constexpr int work_refine(int n) { return kRefinementPasses * work_refine_pass(n); }  // the most
  static constexpr int work_refactor(int n) { return 3000 + n * n * n + 40 * n * n; }
  static constexpr int work_drop(int n) { return 2000 + 300 * n + 16 * n * n; }  // drop_row
  static constexpr int work_release(int n) { return 500 + 50 * n; }                 // release_wrong_rows
  static_assert(work_release(kN) <= kWorkPick, "release_wrong_rows is charged in the pick's reserve");
  static_assert(kWorkPrepare + kWorkColdStart + work_refactor(0) + work_refine(0) + kWorkPick + kWorkTail <=
                    kMinimumWorkBudget,
                "the smallest accepted budget must cover a solve of the empty set");

  int refine_passes_affordable() const { return afford(work_refine(n_active_)) ? kRefinementPasses : 1; }
  // The budget always keeps a pick of the next target and kWorkTail for the end of the solve.
  bool afford(int units) const { return budget_ <= 0 || work_ + units + kWorkPick + kWorkTail <= budget_; }
  void charge(int units) { work_ += units; }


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
  int budget_ = 0;  // work units per solve, <= 0: none
  bool warm_start_enabled_ = true;
  bool configured_ = false;
  bool has_warm_start_ = false;

  // Per-solve data and iterates.
  Eigen::Matrix<Scalar, 3, T> reference_;   // theta_goal, P_T0, P_T1 per stage
  Eigen::Matrix<Scalar, T, 1> theta_free_;
  Eigen::Matrix<Scalar, kNx, T> weighted_error_;  // W_k e_k of the last simulation (simulate's scratch)
  model::StateVector<Scalar> x0_;
  model::InputVector<Scalar> u_prev_;
  Vec u_, residual_, step_;
  RowVec lower_, upper_, a_, y_;
  std::array<signed char, kRows> role_{};
  std::array<signed char, kRows> side_{};   // +1: upper bound, -1: lower bound (of active/saturated rows)
  std::array<int, kN + 1> active_{};        // the equality rows E, in the order of the factor's rows (+1 scratch)
  int n_active_ = 0;
  int resolved_at_step_ = -1;           // the dual step of this solve at which resolve_set() last ran
  int work_ = 0;                        // work units charged by this solve
  bool budget_exhausted_ = false;
  bool previous_plan_valid_ = false;    // solution_.inputs holds the previous solve's plan, same problem
  std::array<Scalar, kPacked> factor_{};    // L, L L' = W~_EE, packed lower triangle by rows
  std::array<Scalar, kN> z_{};
  std::array<Scalar, kN> dmu_{};
  std::array<Scalar, kN + 1> dual_change_{};
  Solution solution_;
};

// The solver as the controller uses it: inputs and outputs in Scalar, the active-set linear algebra in Work.
// Work = double by default: W = A H^-1 A' is ill-conditioned (the Hessian's eigenvalues span 3e4) and in
// float32 the dual steps drift on long cold solves; the drift checks and re-solves of the set (resolve_set)
// repair that at the price of extra work on those solves (measured in tests/unit/mpc: float32 within 1e-3 of
// the optimum on every random instance). On the Cortex-M4F, where double is emulated,
// MpcSolver<float, T, float> is the variant the controller and the firmware run.
template <typename Scalar, int T = 20, typename Work = double>
class MpcSolver {
 public:
  using Solution = MpcSolution<Scalar, T>;

  // Defined in mpc_solver_configure.hpp.
  ConfigStatus configure(const model::DiscreteModel<double>& m, const MpcWeights& w, const MpcLimits& l,
                         const MpcSettings& s);
  const Solution& solve(const model::StateVector<Scalar>& x0, const model::InputVector<Scalar>& previous_input,
                        const Reference<Scalar, T>& reference);

  void reset_warm_start() { core_.reset_warm_start(); }
  void set_max_iterations(int n) { core_.set_max_iterations(n); }
  int max_iterations() const { return core_.max_iterations(); }
  bool configured() const { return core_.configured(); }
  // The last solve's result (what solve() returned).
  const Solution& solution() const {
    if constexpr (std::is_same_v<Scalar, Work>) {
      return core_.solution();
    } else {
      return solution_;
    }
  }

 private:
  MpcSolverCore<Work, T> core_;
  // The solution converted to Scalar; with Scalar == Work the core's own is returned and this takes no room.
  struct NoCopy {};
  std::conditional_t<std::is_same_v<Scalar, Work>, NoCopy, Solution> solution_;
};

// The solver of JointController and the firmware is instantiated once: solve() and the rest in
// core/src/control/mpc/mpc_solver_float20.cpp (built at -O2 on the firmware), configure() in
// mpc_solver_float20_configure.cpp (at the image's -Os: it runs at start-up only); no other translation unit
// instantiates it.
extern template class MpcSolverCore<float, 20>;
extern template class MpcSolver<float, 20, float>;

}  // namespace softjoint::control::mpc
