#pragma once
// The bodies of MpcSolverCore::configure(), its Cholesky inverse and MpcSolver::configure(): start-up code,
// kept apart from solve() so that the firmware builds them for size (core/src/control/mpc/
// mpc_solver_float20_configure.cpp) and solve() for speed (mpc_solver_float20.cpp, mpc_solver_solve.hpp).

#include <array>
#include <cmath>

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

// Cholesky factor of the packed matrix in hinv_, then its inverse, both in place (Scalar precision). The
// inverse H^-1 = L^-T L^-1 is written row by row from the top, each row's diagonal last: row r of the result
// reads only rows >= r of L^-1 and its own diagonal, which are still intact at that point.
template <typename Scalar, int T>
bool MpcSolverCore<Scalar, T>::invert_packed_in_place() {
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

template <typename Scalar, int T, typename Work>
ConfigStatus MpcSolver<Scalar, T, Work>::configure(const model::DiscreteModel<double>& m, const MpcWeights& w,
                                                   const MpcLimits& l, const MpcSettings& s) {
  return core_.configure(m, w, l, s);
}

}  // namespace softjoint::control::mpc
