#pragma once
// Internal to core/src/estimation: the measurement update and covariance hygiene both filters share.
//
// The filters keep x and P in fixed-size Eigen types (their State structs), but do the per-step arithmetic on
// plain N x N arrays: for N = 2, 3 the explicit loops are what an optimizing compiler makes of Eigen anyway,
// the float operation count on the Cortex-M4 is visible, and unoptimized sanitizer builds (the unit tests,
// thousands of filter steps) run about 30 times faster than with Eigen expression templates at -O0.

#include <Eigen/Core>
#include <cmath>

namespace softjoint::estimation::detail {

template <typename Scalar, int N>
struct Gaussian {
  Scalar x[N];
  Scalar P[N][N];
};

template <typename Scalar, int N>
Gaussian<Scalar, N> load(const Eigen::Matrix<Scalar, N, 1>& x, const Eigen::Matrix<Scalar, N, N>& P) {
  Gaussian<Scalar, N> g;
  const Scalar* xd = x.data();
  const Scalar* pd = P.data();  // column-major
  for (int i = 0; i < N; ++i) {
    g.x[i] = xd[i];
    for (int j = 0; j < N; ++j) g.P[i][j] = pd[i + N * j];
  }
  return g;
}

template <typename Scalar, int N>
void store(const Gaussian<Scalar, N>& g, Eigen::Matrix<Scalar, N, 1>& x, Eigen::Matrix<Scalar, N, N>& P) {
  Scalar* xd = x.data();
  Scalar* pd = P.data();
  for (int i = 0; i < N; ++i) {
    xd[i] = g.x[i];
    for (int j = 0; j < N; ++j) pd[i + N * j] = g.P[i][j];
  }
}

// P = (P + P') / 2, exactly symmetric afterwards (a + b == b + a in floating point).
template <typename Scalar, int N>
void symmetrize(Scalar (&P)[N][N]) {
  for (int i = 0; i < N; ++i) {
    for (int j = i + 1; j < N; ++j) {
      const Scalar m = Scalar(0.5) * (P[i][j] + P[j][i]);
      P[i][j] = m;
      P[j][i] = m;
    }
  }
}

// P = F P F' + Q.
template <typename Scalar, int N>
void propagate(Scalar (&P)[N][N], const Scalar (&F)[N][N], const Scalar (&Q)[N][N]) {
  Scalar FP[N][N];
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) {
      Scalar acc = Scalar(0);
      for (int k = 0; k < N; ++k) acc += F[i][k] * P[k][j];
      FP[i][j] = acc;
    }
  }
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) {
      Scalar acc = Q[i][j];
      for (int k = 0; k < N; ++k) acc += FP[i][k] * F[j][k];
      P[i][j] = acc;
    }
  }
  symmetrize(P);
}

enum class UpdateResult { kApplied, kGated, kDegenerate };

// One scalar measurement z = H x + v, var(v) = r, given the innovation nu = z - h(x). Refuses the sample when
// nu^2 / S exceeds gate_chi2. The covariance update is Joseph's form, (I - K H) P (I - K H)' + K r K', which
// stays symmetric positive semi-definite under rounding (the short form P - K H P does not in float). For a
// scalar measurement it expands, for any gain K, to
//   P - K (P H)' - (P H) K' + (H P H' + r) K K',
// which is O(N^2) instead of the two N x N products, and symmetric by construction (each entry is computed
// from the same terms as its mirror).
// frozen (optional): states whose gain is held at zero, so that this measurement leaves their estimate alone
// (a Schmidt "consider" update: their uncertainty still enters S and the cross-covariances). Joseph's form holds
// for any gain, so P stays the covariance of the estimate.
template <typename Scalar, int N>
UpdateResult scalar_update(Gaussian<Scalar, N>& g, const Scalar (&H)[N], Scalar nu, Scalar r,
                           Scalar gate_chi2, const bool* frozen = nullptr) {
  Scalar PH[N];
  Scalar S = r;
  for (int i = 0; i < N; ++i) {
    Scalar acc = Scalar(0);
    for (int j = 0; j < N; ++j) acc += g.P[i][j] * H[j];
    PH[i] = acc;
    S += H[i] * acc;
  }
  if (!(S > Scalar(0)) || !std::isfinite(S)) return UpdateResult::kDegenerate;
  if (nu * nu > gate_chi2 * S) return UpdateResult::kGated;
  Scalar K[N];
  for (int i = 0; i < N; ++i) {
    K[i] = (frozen != nullptr && frozen[i]) ? Scalar(0) : PH[i] / S;
    g.x[i] += K[i] * nu;
  }
  for (int i = 0; i < N; ++i) {
    for (int j = i; j < N; ++j) {
      const Scalar v = g.P[i][j] - K[i] * PH[j] - PH[i] * K[j] + S * K[i] * K[j];
      g.P[i][j] = v;
      g.P[j][i] = v;
    }
  }
  return UpdateResult::kApplied;
}

// Finite and positive definite: the Cholesky factorization exists with positive pivots.
template <typename Scalar, int N>
bool healthy(const Gaussian<Scalar, N>& g) {
  for (int i = 0; i < N; ++i) {
    if (!std::isfinite(g.x[i])) return false;
    for (int j = 0; j < N; ++j) {
      if (!std::isfinite(g.P[i][j])) return false;
    }
  }
  Scalar L[N][N] = {};
  for (int j = 0; j < N; ++j) {
    Scalar d = g.P[j][j];
    for (int k = 0; k < j; ++k) d -= L[j][k] * L[j][k];
    if (!(d > Scalar(0))) return false;
    L[j][j] = std::sqrt(d);
    for (int i = j + 1; i < N; ++i) {
      Scalar v = g.P[i][j];
      for (int k = 0; k < j; ++k) v -= L[i][k] * L[j][k];
      L[i][j] = v / L[j][j];
    }
  }
  return true;
}

// z and h both come from atan2, so their difference lies in (-2 pi, 2 pi); one turn brings it into [-pi, pi].
template <typename Scalar>
Scalar wrap_angle(Scalar a) {
  const Scalar pi = Scalar(3.14159265358979323846);
  if (a > pi) return a - Scalar(2) * pi;
  if (a < -pi) return a + Scalar(2) * pi;
  return a;
}

template <typename Scalar>
bool step_acceptable(Scalar dt_s, Scalar max_step_s) {
  return std::isfinite(dt_s) && dt_s > Scalar(0) && dt_s <= max_step_s;
}

}  // namespace softjoint::estimation::detail
