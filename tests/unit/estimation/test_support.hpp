#pragma once
// Small helpers shared by the estimation tests.

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <vector>

namespace softjoint::estimation::synth {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDeg = kPi / 180.0;

// Arms Eigen's run-time allocation check (the tests are built with EIGEN_RUNTIME_NO_MALLOC) for its lifetime:
// any heap allocation by Eigen inside the filters aborts the test.
class NoEigenMalloc {
 public:
  NoEigenMalloc() { Eigen::internal::set_is_malloc_allowed(false); }
  ~NoEigenMalloc() { Eigen::internal::set_is_malloc_allowed(true); }
  NoEigenMalloc(const NoEigenMalloc&) = delete;
  NoEigenMalloc& operator=(const NoEigenMalloc&) = delete;
};

struct ErrorStats {
  double rms = 0.0;
  double max_abs = 0.0;
};

// RMS and largest magnitude of e[from..].
inline ErrorStats error_stats(const std::vector<double>& e, std::size_t from) {
  ErrorStats s;
  double sum2 = 0.0;
  std::size_t n = 0;
  for (std::size_t i = from; i < e.size(); ++i) {
    sum2 += e[i] * e[i];
    s.max_abs = std::fmax(s.max_abs, std::fabs(e[i]));
    ++n;
  }
  s.rms = n > 0 ? std::sqrt(sum2 / static_cast<double>(n)) : 0.0;
  return s;
}

// Two-sided 95 % interval of the average of 50 independent chi-square(d) variables, i.e.
// chi2inv({0.025, 0.975}, 50 d) / 50 (scipy.stats.chi2.ppf).
inline constexpr int kMonteCarloRuns = 50;
inline constexpr double kAnees2Low = 1.4844, kAnees2High = 2.5912;  // d = 2
inline constexpr double kAnees3Low = 2.3597, kAnees3High = 3.7160;  // d = 3
inline constexpr double kAnees7Low = 6.0013, kAnees7High = 8.0745;  // d = 7 (the joint filter's full state)

}  // namespace softjoint::estimation::synth
