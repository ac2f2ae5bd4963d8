#pragma once
// Inverse of a symmetric positive definite matrix in place, by a plain Cholesky factorization in loops over the
// matrix's own storage (no temporaries: configure() runs on the firmware's 8 KiB stack). Used at configure time
// by the solvers. Eigen's LLT on matrices of this size goes through its blocked kernels, which reserve a heap
// workspace; the firmware's link check forbids malloc.

#include <Eigen/Core>
#include <cmath>

namespace softjoint::control {

// *m (only its lower triangle is read) becomes its inverse (both triangles). Returns false if the matrix is not
// numerically positive definite; *m is then partly overwritten.
template <typename S, int N>
bool spd_invert_in_place(Eigen::Matrix<S, N, N>* m) {
  Eigen::Matrix<S, N, N>& a = *m;
  // Cholesky: L in the lower triangle.
  for (int j = 0; j < N; ++j) {
    S diagonal = a(j, j);
    for (int k = 0; k < j; ++k) diagonal -= a(j, k) * a(j, k);
    if (!(diagonal > S(0)) || !std::isfinite(diagonal)) return false;
    a(j, j) = std::sqrt(diagonal);
    for (int i = j + 1; i < N; ++i) {
      S v = a(i, j);
      for (int k = 0; k < j; ++k) v -= a(i, k) * a(j, k);
      a(i, j) = v / a(j, j);
    }
  }
  // L^-1 by columns, in place: element (i, j) needs L(i, k >= j) (columns not yet inverted) and L^-1(k < i, j).
  for (int j = 0; j < N; ++j) {
    const S djj = S(1) / a(j, j);
    a(j, j) = djj;
    for (int i = j + 1; i < N; ++i) {
      S v = a(i, j) * djj;
      for (int k = j + 1; k < i; ++k) v += a(i, k) * a(k, j);
      a(i, j) = -v / a(i, i);
    }
  }
  // M^-1 = L^-T L^-1, row by row from the top, each row's diagonal last (it reads rows >= r of L^-1 only).
  for (int r = 0; r < N; ++r) {
    for (int c = 0; c <= r; ++c) {
      S v = S(0);
      for (int k = r; k < N; ++k) v += a(k, r) * a(k, c);
      a(r, c) = v;
    }
  }
  for (int r = 0; r < N; ++r) {
    for (int c = r + 1; c < N; ++c) a(r, c) = a(c, r);
  }
  return true;
}

}  // namespace softjoint::control
