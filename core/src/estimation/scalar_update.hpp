#pragma once
// Internal to core/src/estimation: the measurement update and covariance hygiene both filters share.
//
// The filters keep x and P in fixed-size Eigen types (their State structs), but do the per-step arithmetic on
// plain N x N arrays: for N = 2, 3 the explicit loops are what an optimizing compiler makes of Eigen anyway,
// the float operation count on the Cortex-M4 is visible, and unoptimized sanitizer builds (the unit tests,
// thousands of filter steps) run about 30 times faster than with Eigen expression templates at -O0.

#include <Eigen/Core>
#include <cmath>
#include <cstring>
#include <limits>

namespace softjoint::estimation::detail {

template <typename Scalar, int N>
struct Gaussian {
  Scalar x[N];
  Scalar P[N][N];
};

// P is symmetric (every function here writes both triangles alike), so Eigen's column-major storage is also
// its row-major one: plain copies.
template <typename Scalar, int N>
Gaussian<Scalar, N> load(const Eigen::Matrix<Scalar, N, 1>& x, const Eigen::Matrix<Scalar, N, N>& P) {
  Gaussian<Scalar, N> g;
  std::memcpy(g.x, x.data(), sizeof g.x);
  std::memcpy(g.P, P.data(), sizeof g.P);
  return g;
}

template <typename Scalar, int N>
void store(const Gaussian<Scalar, N>& g, Eigen::Matrix<Scalar, N, 1>& x, Eigen::Matrix<Scalar, N, N>& P) {
  std::memcpy(x.data(), g.x, sizeof g.x);
  std::memcpy(P.data(), g.P, sizeof g.P);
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

// A measurement row H by its nonzero entries (indices ascending, count of them used): the filters' rows have 1
// to 5 of N. P H' summed over those alone is the same sum as over all N (a product with an exact zero adds
// nothing). One capacity per filter keeps one instantiation of the update in the image.
template <typename Scalar, int Capacity>
struct SparseRow {
  int count;
  int index[Capacity];
  Scalar value[Capacity];
};

// One scalar measurement z = H x + v, var(v) = r, given the innovation nu = z - h(x). Refuses the sample when
// nu^2 / S exceeds gate_chi2. The covariance update is Joseph's form, (I - K H) P (I - K H)' + K r K', which
// stays symmetric positive semi-definite under rounding (the short form P - K H P does not in float). For a
// scalar measurement and any gain K it expands to
//   P - K (P H)' - (P H) K' + S K K'  =  P - K w' - (P H) K',   w = P H - S K,
// O(N^2) instead of the two N x N products, two multiply-adds per entry; only the upper triangle is computed
// and mirrored, so P stays exactly symmetric. With the optimal gain w is the rounding residual of P H - S K.
// P being symmetric, P H is summed along the rows of P at H's nonzeros (contiguous, bit for bit the same).
// frozen (optional): states whose gain is held at zero, so that this measurement leaves their estimate alone
// (a Schmidt "consider" update: their uncertainty still enters S and the cross-covariances; there w = P H).
// Joseph's form holds for any gain, so P stays the covariance of the estimate.
// Not inlined: one copy serves every row of a filter (flash; a call costs a dozen instructions).
template <typename Scalar, int N, int Capacity>
[[gnu::noinline]] UpdateResult scalar_update(Gaussian<Scalar, N>& g, const SparseRow<Scalar, Capacity>& H, Scalar nu, Scalar r,
                           Scalar gate_chi2, const bool* frozen = nullptr) {
  Scalar PH[N] = {};
  for (int m = 0; m < H.count; ++m) {
    const Scalar* row = g.P[H.index[m]];
    const Scalar h = H.value[m];
#pragma GCC unroll 8
    for (int i = 0; i < N; ++i) PH[i] += row[i] * h;
  }
  Scalar S = r;
  for (int m = 0; m < H.count; ++m) S += H.value[m] * PH[H.index[m]];
  if (!(S > Scalar(0)) || !std::isfinite(S)) return UpdateResult::kDegenerate;
  if (nu * nu > gate_chi2 * S) return UpdateResult::kGated;
  Scalar K[N];
  Scalar w[N];
  for (int i = 0; i < N; ++i) {
    K[i] = (frozen != nullptr && frozen[i]) ? Scalar(0) : PH[i] / S;
    w[i] = PH[i] - S * K[i];
    g.x[i] += K[i] * nu;
  }
  for (int i = 0; i < N; ++i) {
    const Scalar k = K[i];
    const Scalar ph = PH[i];
    for (int j = i; j < N; ++j) {
      const Scalar v = g.P[i][j] - k * w[j] - ph * K[j];
      g.P[i][j] = v;
      g.P[j][i] = v;
    }
  }
  return UpdateResult::kApplied;
}

// Finite and positive definite: x finite and the Cholesky factorization of P exists with finite positive
// pivots. P must be symmetric (every function here writes both triangles alike): the factorization reads the
// lower triangle and the diagonal, and a non-finite entry there makes a later pivot NaN or -inf (or, on the
// diagonal, not below +inf), so it fails; the strict upper triangle is checked by 0 * P(i, j), which is 0 for
// a finite entry and NaN for inf or NaN (IEEE; no fast-math here), and the sum is 0 exactly when all are.
template <typename Scalar, int N>
bool healthy(const Gaussian<Scalar, N>& g) {
  Scalar nonfinite = Scalar(0);
  for (int i = 0; i < N; ++i) {
    nonfinite += Scalar(0) * g.x[i];
    for (int j = i + 1; j < N; ++j) nonfinite += Scalar(0) * g.P[i][j];
  }
  if (!(nonfinite == Scalar(0))) return false;
  constexpr Scalar kMax = std::numeric_limits<Scalar>::max();
  Scalar L[N][N];  // lower triangle only
  for (int j = 0; j < N; ++j) {
    Scalar d = g.P[j][j];
    for (int k = 0; k < j; ++k) d -= L[j][k] * L[j][k];
    if (!(d > Scalar(0) && d <= kMax)) return false;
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
