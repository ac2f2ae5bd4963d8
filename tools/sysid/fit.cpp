#include "fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>

namespace softjoint::sysid {

std::vector<double> nelder_mead(const std::function<double(const std::vector<double>&)>& f, std::vector<double> x0,
                                const std::vector<double>& step, int max_evaluations) {
  const size_t n = x0.size();
  std::vector<std::vector<double>> simplex(n + 1, x0);
  for (size_t i = 0; i < n; ++i) simplex[i + 1][i] += step[i];
  std::vector<double> value(n + 1);
  int evaluations = 0;
  for (size_t i = 0; i <= n; ++i) value[i] = f(simplex[i]), ++evaluations;
  auto blend = [&](const std::vector<double>& a, const std::vector<double>& b, double t) {
    std::vector<double> r(n);
    for (size_t j = 0; j < n; ++j) r[j] = a[j] + t * (b[j] - a[j]);
    return r;
  };
  while (evaluations < max_evaluations) {
    std::vector<size_t> order(n + 1);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return value[a] < value[b]; });
    const size_t best = order[0], worst = order[n], second = order[n - 1];
    if (std::fabs(value[worst] - value[best]) <= 1e-12 * (std::fabs(value[best]) + 1e-30)) break;
    std::vector<double> centroid(n, 0.0);
    for (size_t i = 0; i <= n; ++i) {
      if (i == worst) continue;
      for (size_t j = 0; j < n; ++j) centroid[j] += simplex[i][j] / static_cast<double>(n);
    }
    const std::vector<double> reflected = blend(centroid, simplex[worst], -1.0);
    const double fr = f(reflected);
    ++evaluations;
    if (fr < value[best]) {
      const std::vector<double> expanded = blend(centroid, simplex[worst], -2.0);
      const double fe = f(expanded);
      ++evaluations;
      if (fe < fr) {
        simplex[worst] = expanded, value[worst] = fe;
      } else {
        simplex[worst] = reflected, value[worst] = fr;
      }
    } else if (fr < value[second]) {
      simplex[worst] = reflected, value[worst] = fr;
    } else {
      const std::vector<double> contracted = blend(centroid, simplex[worst], 0.5);
      const double fc = f(contracted);
      ++evaluations;
      if (fc < value[worst]) {
        simplex[worst] = contracted, value[worst] = fc;
      } else {
        for (size_t i = 0; i <= n; ++i) {
          if (i == best) continue;
          simplex[i] = blend(simplex[best], simplex[i], 0.5);
          value[i] = f(simplex[i]);
          ++evaluations;
        }
      }
    }
  }
  const size_t best = static_cast<size_t>(std::min_element(value.begin(), value.end()) - value.begin());
  return simplex[best];
}

std::vector<double> simulate_pressure(double a, double b, double p0, const std::vector<double>& pd, double dt_s) {
  // Exact for P_D held over each step: P[k+1] = e^{-a dt} P[k] + (b/a)(1 - e^{-a dt}) P_D[k].
  const double decay = std::exp(-a * dt_s);
  std::vector<double> p(pd.size());
  double x = p0;
  for (size_t k = 0; k < pd.size(); ++k) {
    p[k] = x;
    x = decay * x + (b / a) * (1.0 - decay) * pd[k];
  }
  return p;
}

PressureFit fit_pressure_model(const std::vector<PressureSegment>& segments) {
  auto cost = [&](const std::vector<double>& x) {
    const double a = std::exp(x[0]), b = std::exp(x[1]);
    double sum = 0.0;
    size_t count = 0;
    for (const PressureSegment& s : segments) {
      const std::vector<double> model = simulate_pressure(a, b, s.p_kPa.front(), s.pd_kPa, s.dt_s);
      for (size_t k = 0; k < model.size(); ++k) sum += (model[k] - s.p_kPa[k]) * (model[k] - s.p_kPa[k]);
      count += model.size();
    }
    return sum / static_cast<double>(std::max<size_t>(count, 1));
  };
  const std::vector<double> x = nelder_mead(cost, {std::log(10.0), std::log(10.0)}, {0.5, 0.5}, 400);
  return PressureFit{std::exp(x[0]), std::exp(x[1]), std::sqrt(cost(x))};
}

bool fit_tangent_plane(const std::vector<SurfacePoint>& points, double op0, double op1, double window,
                       PlaneFit* out) {
  Eigen::Matrix<double, 6, 6> normal = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
  int used = 0;
  for (const SurfacePoint& p : points) {
    const double d0 = p.p0_kPa - op0, d1 = p.p1_kPa - op1;
    if (std::fabs(d0) > window || std::fabs(d1) > window) continue;
    Eigen::Matrix<double, 6, 1> row;
    row << 1.0, d0, d1, d0 * d0, d0 * d1, d1 * d1;
    normal += row * row.transpose();
    rhs += row * p.theta_rad;
    ++used;
  }
  if (used < 6) return false;
  const Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu(normal);
  if (!lu.isInvertible()) return false;
  const Eigen::Matrix<double, 6, 1> c = lu.solve(rhs);
  double smooth = 0.0, plane = 0.0;
  for (const SurfacePoint& p : points) {
    const double d0 = p.p0_kPa - op0, d1 = p.p1_kPa - op1;
    if (std::fabs(d0) > window || std::fabs(d1) > window) continue;
    const double q = c(0) + c(1) * d0 + c(2) * d1 + c(3) * d0 * d0 + c(4) * d0 * d1 + c(5) * d1 * d1;
    const double l = c(0) + c(1) * d0 + c(2) * d1;
    smooth += (q - p.theta_rad) * (q - p.theta_rad);
    plane += (l - p.theta_rad) * (l - p.theta_rad);
  }
  out->alpha2_rad_per_kPa = c(1);
  out->alpha3_rad_per_kPa = c(2);
  out->alpha1_rad = c(0) - c(1) * op0 - c(2) * op1;
  out->smooth_rms_rad = std::sqrt(smooth / used);
  out->plane_rms_rad = std::sqrt(plane / used);
  out->points = used;
  return true;
}

bool fit_static_stiffness(const std::vector<double>& torque, const std::vector<double>& theta, double* k,
                          double* rms) {
  const size_t n = torque.size();
  if (n < 2 || theta.size() != n) return false;
  const double mt = std::accumulate(torque.begin(), torque.end(), 0.0) / static_cast<double>(n);
  const double ma = std::accumulate(theta.begin(), theta.end(), 0.0) / static_cast<double>(n);
  double stt = 0.0, sta = 0.0;
  for (size_t i = 0; i < n; ++i) {
    stt += (torque[i] - mt) * (torque[i] - mt);
    sta += (torque[i] - mt) * (theta[i] - ma);
  }
  if (stt <= 0.0 || sta <= 0.0) return false;
  const double slope = sta / stt;  // rad per N m
  double sum = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double r = ma + slope * (torque[i] - mt) - theta[i];
    sum += r * r;
  }
  *k = 1.0 / slope;
  *rms = std::sqrt(sum / static_cast<double>(n));
  return true;
}

namespace {
// The plane offset c that puts the segment's last 0.3 s on the plane of its pressures.
double final_plane_offset(const AngleSegment& s, double alpha2, double alpha3) {
  const size_t n = std::min<size_t>(s.theta_rad.size(), static_cast<size_t>(std::lround(0.3 / s.dt_s)));
  double sum = 0.0;
  for (size_t k = s.theta_rad.size() - n; k < s.theta_rad.size(); ++k) {
    sum += s.theta_rad[k] - alpha2 * s.p0[k] - alpha3 * s.p1[k];
  }
  return n > 0 ? sum / static_cast<double>(n) : 0.0;
}
}  // namespace

std::vector<double> simulate_angle(const AngleSegment& s, double alpha2, double alpha3, double ks_over_i,
                                   double kd_over_i, AngleModel model) {
  std::vector<double> theta(s.theta_rad.size());
  if (theta.empty()) return theta;
  const double offset = model == AngleModel::kEquilibriumPlane ? final_plane_offset(s, alpha2, alpha3) : 0.0;
  double th = s.theta_rad.front();
  double om = s.thetadot0_rad_per_s;
  for (size_t k = 0; k < theta.size(); ++k) {
    theta[k] = th;
    const double drive = model == AngleModel::kEquilibriumPlane
                             ? offset + alpha2 * s.p0[k] + alpha3 * s.p1[k] - th
                             : alpha2 * (s.pd0[k] - s.p0[k]) + alpha3 * (s.pd1[k] - s.p1[k]);
    // Semi-implicit Euler with the damping implicit: stable for any K_d/I at this step.
    om = (om + s.dt_s * ks_over_i * drive) / (1.0 + s.dt_s * kd_over_i);
    th += s.dt_s * om;
  }
  return theta;
}

AngleFit fit_angle_model(const std::vector<AngleSegment>& segments, double alpha2, double alpha3, AngleModel structure) {
  auto cost = [&](const std::vector<double>& x) {
    const double ks = std::exp(x[0]), kd = std::exp(x[1]);
    double sum = 0.0;
    size_t count = 0;
    for (const AngleSegment& s : segments) {
      const std::vector<double> model = simulate_angle(s, alpha2, alpha3, ks, kd, structure);
      for (size_t k = 0; k < model.size(); ++k) sum += (model[k] - s.theta_rad[k]) * (model[k] - s.theta_rad[k]);
      count += model.size();
    }
    return sum / static_cast<double>(std::max<size_t>(count, 1));
  };
  // The valley of this cost is long and narrow (only a combination of the two is well determined by a
  // step), so a fine logarithmic grid picks the start: K_s/I in 10..1e5 1/s^2, K_d/I in 0.1..1e4 1/s.
  std::vector<double> best = {std::log(1000.0), std::log(100.0)};
  double best_cost = cost(best);
  for (int i = 0; i <= 32; ++i) {
    for (int j = 0; j <= 40; ++j) {
      const std::vector<double> x = {std::log(10.0) + i * std::log(10.0) / 8.0, std::log(0.1) + j * std::log(10.0) / 8.0};
      const double c = cost(x);
      if (c < best_cost) best = x, best_cost = c;
    }
  }
  best = nelder_mead(cost, best, {0.1, 0.1}, 400);
  return AngleFit{std::exp(best[0]), std::exp(best[1]), std::sqrt(cost(best))};
}

}  // namespace softjoint::sysid
