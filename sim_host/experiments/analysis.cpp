#include "analysis.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace softjoint::experiments {

ReachResult error_after_reach(const Series& s, double band) {
  ReachResult r;
  std::size_t begin = 0;
  const std::size_t n = s.t_s.size();
  while (begin < n) {
    std::size_t end = begin + 1;
    while (end < n && std::fabs(s.goal_rad[end] - s.goal_rad[begin]) <= 1e-9) ++end;
    ++r.segments;
    std::size_t reached = begin;
    while (reached < end && std::fabs(s.theta_rad[reached] - s.goal_rad[reached]) > band) ++reached;
    if (reached == end) {
      ++r.not_reached;
    } else {
      double m = 0.0;
      for (std::size_t i = reached; i < end; ++i) m = std::fmax(m, std::fabs(s.theta_rad[i] - s.goal_rad[i]));
      r.per_segment_max_error_rad.push_back(m);
      r.max_error_rad = std::fmax(r.max_error_rad, m);
    }
    begin = end;
  }
  return r;
}

bool fit_sine(const std::vector<double>& t, const std::vector<double>& y, double f_Hz, SineFit* out) {
  if (t.size() < 3 || t.size() != y.size()) return false;
  const double w = 2.0 * 3.14159265358979323846 * f_Hz;
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d aty = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < t.size(); ++i) {
    const Eigen::Vector3d row(std::sin(w * t[i]), std::cos(w * t[i]), 1.0);
    ata += row * row.transpose();
    aty += row * y[i];
  }
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(ata);
  if (ldlt.info() != Eigen::Success || !(std::fabs(ldlt.vectorD().minCoeff()) > 1e-12 * ata.trace())) return false;
  const Eigen::Vector3d c = ldlt.solve(aty);
  // a sin + b cos = A sin(w t + phi) with A cos(phi) = a, A sin(phi) = b.
  out->amplitude = std::hypot(c(0), c(1));
  out->phase_rad = std::atan2(c(1), c(0));
  out->offset = c(2);
  return true;
}

std::optional<double> mean_theta(const closed_loop::RunLog& log, double t_from_s, double t_to_s) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const auto& r : log.rows) {
    if (r.t_s >= t_from_s && r.t_s <= t_to_s) {
      sum += r.theta_rad;
      ++n;
    }
  }
  if (n == 0) return std::nullopt;
  return sum / static_cast<double>(n);
}

Deviation deviation_after(const closed_loop::RunLog& log, double t_event_s, double t_to_s, double reference_rad,
                          double band_rad) {
  Deviation d;
  double last_outside = -1.0;
  double last_t = t_event_s;
  for (const auto& r : log.rows) {
    if (r.t_s < t_event_s || r.t_s > t_to_s) continue;
    const double e = std::fabs(r.theta_rad - reference_rad);
    d.peak_rad = std::fmax(d.peak_rad, e);
    if (e > band_rad) last_outside = r.t_s;
    last_t = r.t_s;
  }
  if (last_outside < 0.0) {
    d.recovery_s = 0.0;
  } else if (last_outside < last_t) {
    d.recovery_s = last_outside - t_event_s;
  }
  return d;
}

EstimateError estimate_error(const closed_loop::RunLog& log, double t_from_s, double t_to_s) {
  EstimateError e;
  double sum2 = 0.0;
  for (const auto& r : log.rows) {
    if (r.t_s < t_from_s || r.t_s > t_to_s) continue;
    const double d = r.theta_estimate_rad - r.theta_rad;
    e.max_rad = std::fmax(e.max_rad, std::fabs(d));
    sum2 += d * d;
    ++e.samples;
  }
  if (e.samples > 0) e.rms_rad = std::sqrt(sum2 / static_cast<double>(e.samples));
  return e;
}

std::optional<double> valve_saturated_pct(const closed_loop::RunLog& log, double t_from_s, double t_to_s) {
  std::size_t n = 0, saturated = 0;
  for (const auto& r : log.rows) {
    if (r.t_s < t_from_s || r.t_s > t_to_s) continue;
    ++n;
    if (std::fabs(r.valve_command[0]) >= 0.999 || std::fabs(r.valve_command[1]) >= 0.999) ++saturated;
  }
  if (n == 0) return std::nullopt;
  return 100.0 * static_cast<double>(saturated) / static_cast<double>(n);
}

namespace {
// One pass of a 2nd-order Butterworth high-pass (bilinear transform, prewarped) over y, in place.
void highpass_pass(std::vector<double>& y, double cutoff_Hz, double dt_s) {
  const double k = std::tan(3.14159265358979323846 * cutoff_Hz * dt_s);
  const double q = std::sqrt(2.0);
  const double norm = 1.0 / (1.0 + q * k + k * k);
  const double b0 = norm, b1 = -2.0 * norm, b2 = norm;
  const double a1 = 2.0 * (k * k - 1.0) * norm, a2 = (1.0 - q * k + k * k) * norm;
  double x1 = y.empty() ? 0.0 : y.front(), x2 = x1, y1 = 0.0, y2 = 0.0;
  for (double& v : y) {
    const double x0 = v;
    const double out = b0 * x0 + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
    x2 = x1, x1 = x0, y2 = y1, y1 = out;
    v = out;
  }
}
}  // namespace

std::optional<double> oscillation_pp_rad(const closed_loop::RunLog& log, double t_from_s, double t_to_s,
                                         double cutoff_Hz) {
  std::vector<double> theta;
  double first_t = 0.0, last_t = 0.0;
  for (const auto& r : log.rows) {
    if (r.t_s < t_from_s || r.t_s > t_to_s) continue;
    if (theta.empty()) first_t = r.t_s;
    last_t = r.t_s;
    theta.push_back(r.theta_rad);
  }
  if (theta.size() < 3 || last_t - first_t < 0.5) return std::nullopt;
  const double dt = (last_t - first_t) / static_cast<double>(theta.size() - 1);
  highpass_pass(theta, cutoff_Hz, dt);
  std::reverse(theta.begin(), theta.end());
  highpass_pass(theta, cutoff_Hz, dt);
  const std::size_t skip = static_cast<std::size_t>(0.2 / dt);
  double lo = 1e300, hi = -1e300;
  for (std::size_t i = skip; i + skip < theta.size(); ++i) {
    lo = std::fmin(lo, theta[i]);
    hi = std::fmax(hi, theta[i]);
  }
  return hi - lo;
}

}  // namespace softjoint::experiments
