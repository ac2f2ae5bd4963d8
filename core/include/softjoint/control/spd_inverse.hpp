#pragma once
// Inverse of a symmetric positive definite matrix by a plain Cholesky factorization, in loops over fixed-size
// storage. Used at configure time by the solvers. Eigen's LLT on matrices of this size goes through its blocked
// kernels, which reserve a heap workspace; the firmware's link check forbids malloc.

#include <Eigen/Core>
#include <cmath>

namespace softjoint::control {

// Returns false (leaving *out untouched) if the matrix is not numerically positive definite.
template <int N>
bool spd_inverse(const Eigen::Matrix<double, N, N>& m, Eigen::Matrix<double, N, N>* out) {
  Eigen::Matrix<double, N, N> l = Eigen::Matrix<double, N, N>::Zero();
  for (int j = 0; j < N; ++j) {
    double diagonal = m(j, j);
    for (int k = 0; k < j; ++k) diagonal -= l(j, k) * l(j, k);
    if (!(diagonal > 0.0) || !std::isfinite(diagonal)) return false;
    l(j, j) = std::sqrt(diagonal);
    for (int i = j + 1; i < N; ++i) {
      double v = m(i, j);
      for (int k = 0; k < j; ++k) v -= l(i, k) * l(j, k);
      l(i, j) = v / l(j, j);
    }
  }
  // inv(M) = inv(L)^T inv(L); inv(L) by forward substitution, column by column.
  Eigen::Matrix<double, N, N> l_inv = Eigen::Matrix<double, N, N>::Zero();
  for (int c = 0; c < N; ++c) {
    for (int i = c; i < N; ++i) {
      double v = (i == c) ? 1.0 : 0.0;
      for (int k = c; k < i; ++k) v -= l(i, k) * l_inv(k, c);
      l_inv(i, c) = v / l(i, i);
    }
  }
  Eigen::Matrix<double, N, N> inverse;
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j <= i; ++j) {
      double v = 0.0;
      for (int k = i; k < N; ++k) v += l_inv(k, i) * l_inv(k, j);
      inverse(i, j) = v;
      inverse(j, i) = v;
    }
  }
  *out = inverse;
  return true;
}

}  // namespace softjoint::control
