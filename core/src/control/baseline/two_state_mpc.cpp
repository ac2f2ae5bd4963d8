#include "softjoint/control/baseline/two_state_mpc.hpp"

#include <Eigen/LU>
#include <array>
#include <cmath>

#include "softjoint/control/spd_inverse.hpp"

namespace softjoint::control::baseline {
namespace {

template <typename Scalar>
Scalar clamp(Scalar v, Scalar lo, Scalar hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

template <typename... Values>
bool finite_all(Values... values) {
  return (std::isfinite(values) && ...);
}

}  // namespace

const char* to_string(TwoStateConfigStatus status) {
  switch (status) {
    case TwoStateConfigStatus::kOk: return "ok";
    case TwoStateConfigStatus::kInvalidJointModel: return "joint model parameters invalid";
    case TwoStateConfigStatus::kBadStep: return "MPC step must be a positive number of seconds";
    case TwoStateConfigStatus::kBadWeights: return "weights must be finite, >= 0, and Q or W > 0";
    case TwoStateConfigStatus::kBadLimits: return "theta_e box empty or step limit <= 0";
    case TwoStateConfigStatus::kBadSettings: return "iterations < 1, rho <= 0, sigma < 0 or relaxation outside (0, 2)";
    case TwoStateConfigStatus::kSingular: return "the model or the ADMM system is singular";
  }
  return "unknown";
}

PressurePair pressures_for_equilibrium_angle(const model::JointParams& j, float theta_e_rad,
                                             float stiffness_pressure_kPa, float p_min_kPa, float p_max_kPa) {
  const double ps = static_cast<double>(stiffness_pressure_kPa);
  const double d = (static_cast<double>(theta_e_rad) - j.alpha1_rad - (j.alpha2_rad_per_kPa + j.alpha3_rad_per_kPa) * ps) /
                   (j.alpha2_rad_per_kPa - j.alpha3_rad_per_kPa);
  PressurePair out;
  out.p_d0_kPa = clamp(static_cast<float>(ps + d), p_min_kPa, p_max_kPa);
  out.p_d1_kPa = clamp(static_cast<float>(ps - d), p_min_kPa, p_max_kPa);
  return out;
}

template <typename Scalar, int T>
TwoStateConfigStatus TwoStateMpc<Scalar, T>::validate(const model::JointParams& joint, double dt_s,
                                                      const TwoStateWeights& w, const TwoStateLimits& l,
                                                      const TwoStateSettings& s) {
  if (model::validate(joint) != model::ParamsStatus::kOk) return TwoStateConfigStatus::kInvalidJointModel;
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return TwoStateConfigStatus::kBadStep;
  if (!finite_all(w.angle_per_rad2, w.velocity_per_rad2_s2, w.input_per_rad2) || w.angle_per_rad2 < 0 ||
      w.velocity_per_rad2_s2 < 0 || w.input_per_rad2 < 0 || (w.angle_per_rad2 == 0 && w.input_per_rad2 == 0)) {
    return TwoStateConfigStatus::kBadWeights;
  }
  if (!finite_all(l.theta_min_rad, l.theta_max_rad, l.step_max_rad) || !(l.theta_min_rad < l.theta_max_rad) ||
      !(l.step_max_rad > 0)) {
    return TwoStateConfigStatus::kBadLimits;
  }
  if (s.max_iterations < 1 || !(s.rho > 0) || !(s.sigma >= 0) || !(s.relaxation > 0 && s.relaxation < 2) ||
      !finite_all(s.rho, s.sigma, s.relaxation)) {
    return TwoStateConfigStatus::kBadSettings;
  }

  const double ks_over_i = joint.stiffness_Nm_per_rad / joint.inertia_kg_m2;
  Eigen::Matrix2d a;
  a << -joint.damping_Nm_s_per_rad / joint.inertia_kg_m2, -ks_over_i, 1.0, 0.0;
  const Eigen::Matrix2d left = Eigen::Matrix2d::Identity() - a * (0.5 * dt_s);
  if (std::abs(left.determinant()) < 1e-12) return TwoStateConfigStatus::kSingular;
  return TwoStateConfigStatus::kOk;
}

template <typename Scalar, int T>
TwoStateConfigStatus TwoStateMpc<Scalar, T>::configure(const model::JointParams& joint, double dt_s,
                                                       const TwoStateWeights& w, const TwoStateLimits& l,
                                                       const TwoStateSettings& s) {
  configured_ = false;  // the members are rebuilt in place: a failure below leaves the solver unconfigured
  warm_ = false;
  const TwoStateConfigStatus status = validate(joint, dt_s, w, l, s);
  if (status != TwoStateConfigStatus::kOk) return status;

  // Tustin discretization of xdot = A x + B theta_e, x = [thetadot, theta].
  const double ks_over_i = joint.stiffness_Nm_per_rad / joint.inertia_kg_m2;
  Eigen::Matrix2d a;
  a << -joint.damping_Nm_s_per_rad / joint.inertia_kg_m2, -ks_over_i, 1.0, 0.0;
  const Eigen::Vector2d b(ks_over_i, 0.0);
  const Eigen::Matrix2d left = Eigen::Matrix2d::Identity() - a * (0.5 * dt_s);
  if (std::abs(left.determinant()) < 1e-12) return TwoStateConfigStatus::kSingular;
  const Eigen::Matrix2d left_inverse = left.inverse();
  const Eigen::Matrix2d ad = left_inverse * (Eigen::Matrix2d::Identity() + a * (0.5 * dt_s));
  const Eigen::Vector2d bd = left_inverse * b * dt_s;

  // Condensing: stage k = 1..T (row k - 1) as a map of the inputs theta_e[0..T-1] and of x0. Everything is built
  // in the members (the firmware configures on an 8 KiB stack); the impulse response stays in double.
  std::array<Eigen::Vector2d, T> impulse;  // Ad^m Bd, m = 0..T-1
  Eigen::Vector2d response = bd;
  for (int m = 0; m < T; ++m) {
    impulse[static_cast<size_t>(m)] = response;
    response = ad * response;
  }
  Eigen::Matrix2d power = Eigen::Matrix2d::Identity();  // Ad^k
  for (int k = 1; k <= T; ++k) {
    power = ad * power;
    free_rate_.row(k - 1) = power.row(0).template cast<Scalar>();
    free_theta_.row(k - 1) = power.row(1).template cast<Scalar>();
  }
  // The input-to-stage maps are lower-triangular Toeplitz: G(k, j) = g_{k-j}; their generators are enough.
  for (int m = 0; m < T; ++m) {
    impulse_rate_[static_cast<size_t>(m)] = static_cast<Scalar>(impulse[static_cast<size_t>(m)](0));
    impulse_theta_[static_cast<size_t>(m)] = static_cast<Scalar>(impulse[static_cast<size_t>(m)](1));
  }
  // Hessian entry (i, j) in double: 2 (Q sum_k g_theta(k,i) g_theta(k,j) + R sum_k g_rate(k,i) g_rate(k,j)) + 2 W.
  auto hessian_entry = [&](int i, int j) {
    double h = (i == j) ? 2.0 * w.input_per_rad2 : 0.0;
    for (int k = (i > j ? i : j); k < T; ++k) {
      const Eigen::Vector2d& gi = impulse[static_cast<size_t>(k - i)];
      const Eigen::Vector2d& gj = impulse[static_cast<size_t>(k - j)];
      h += 2.0 * (w.angle_per_rad2 * gi(1) * gj(1) + w.velocity_per_rad2_s2 * gi(0) * gj(0));
    }
    return h;
  };
  double largest = 0.0;
  for (int i = 0; i < T; ++i) largest = std::fmax(largest, hessian_entry(i, i));
  if (!(largest > 0.0) || !std::isfinite(largest)) return TwoStateConfigStatus::kSingular;
  const double scale = 1.0 / largest;  // unit largest diagonal: float-friendly
  // The ADMM system H + sigma I + rho A'A with A = [I; D], D the first differences with row 0 = theta_e[0] (its
  // bounds carry theta_e[-1]): A'A = I + D'D is tridiagonal.
  for (int i = 0; i < T; ++i) {
    for (int j = 0; j <= i; ++j) {
      const double h = hessian_entry(i, j) * scale;
      double ata = 0.0;
      if (i == j) ata = 1.0 + ((i + 1 < T) ? 2.0 : 1.0);
      if (i - j == 1) ata = -1.0;
      system_inverse_(i, j) = static_cast<Scalar>(h + s.rho * ata + (i == j ? s.sigma : 0.0));
    }
  }
  if (!spd_invert_in_place(&system_inverse_) || !system_inverse_.allFinite()) {
    return TwoStateConfigStatus::kSingular;
  }

  ad_ = ad.template cast<Scalar>();
  q_ = static_cast<Scalar>(w.angle_per_rad2 * scale);
  r_ = static_cast<Scalar>(w.velocity_per_rad2_s2 * scale);
  w_ = static_cast<Scalar>(w.input_per_rad2 * scale);
  cost_scale_ = static_cast<Scalar>(scale);
  theta_min_ = static_cast<Scalar>(l.theta_min_rad);
  theta_max_ = static_cast<Scalar>(l.theta_max_rad);
  step_max_ = static_cast<Scalar>(l.step_max_rad);
  rho_ = static_cast<Scalar>(s.rho);
  sigma_ = static_cast<Scalar>(s.sigma);
  relaxation_ = static_cast<Scalar>(s.relaxation);
  max_iterations_ = s.max_iterations;
  configured_ = true;
  warm_ = false;
  return TwoStateConfigStatus::kOk;
}

template <typename Scalar, int T>
const TwoStateSolution<Scalar, T>& TwoStateMpc<Scalar, T>::solve(Scalar theta_rad, Scalar thetadot_rad_per_s,
                                                                 Scalar previous_input_rad, Scalar theta_goal_rad) {
  const Scalar prev = clamp(previous_input_rad, theta_min_ - step_max_, theta_max_ + step_max_);
  solution_.iterations = 0;
  if (!configured_ || !std::isfinite(theta_rad) || !std::isfinite(thetadot_rad_per_s) || !std::isfinite(prev) ||
      !std::isfinite(theta_goal_rad)) {
    // Hold the last input (projected) rather than act on garbage.
    warm_ = false;
    const Scalar held = std::isfinite(prev) ? clamp(prev, theta_min_, theta_max_) : Scalar(0);
    solution_.inputs.setConstant(held);
    solution_.first_input_rad = held;
    return solution_;
  }
  const Eigen::Matrix<Scalar, 2, 1> x0(thetadot_rad_per_s, theta_rad);
  const Vec theta_free = free_theta_ * x0 - Vec::Constant(theta_goal_rad);
  const Vec rate_free = free_rate_ * x0;
  // gradient = 2 (Q G_theta' theta_free + R G_rate' rate_free - W goal), G' v by its Toeplitz generator.
  Vec gradient;
  for (int j = 0; j < T; ++j) {
    Scalar g = Scalar(0);
    for (int r = j; r < T; ++r) {
      g += q_ * impulse_theta_[static_cast<size_t>(r - j)] * theta_free(r) +
           r_ * impulse_rate_[static_cast<size_t>(r - j)] * rate_free(r);
    }
    gradient(j) = Scalar(2) * (g - w_ * theta_goal_rad);
  }
  Rows lower, upper;
  lower.template head<T>().setConstant(theta_min_);
  upper.template head<T>().setConstant(theta_max_);
  lower.template tail<T>().setConstant(-step_max_);
  upper.template tail<T>().setConstant(step_max_);
  lower(T) = prev - step_max_;
  upper(T) = prev + step_max_;

  if (warm_) {
    // Shift the previous solution by one stage.
    for (int k = 0; k + 1 < T; ++k) {
      u_(k) = u_(k + 1);
      z_(k) = z_(k + 1);
      y_(k) = y_(k + 1);
      z_(T + k) = z_(T + k + 1);
      y_(T + k) = y_(T + k + 1);
    }
    z_(T) = u_(0);  // row 0 of D is theta_e[0] itself
  } else {
    u_.setConstant(clamp(prev, theta_min_, theta_max_));
    z_.template head<T>() = u_;
    z_(T) = u_(0);
    z_.template tail<T - 1>().setZero();
    y_.setZero();
  }

  auto apply_a = [](const Vec& u, Rows* out) {
    out->template head<T>() = u;
    (*out)(T) = u(0);
    for (int k = 1; k < T; ++k) (*out)(T + k) = u(k) - u(k - 1);
  };
  auto apply_at = [](const Rows& v) {
    Vec out = v.template head<T>();
    out(0) += v(T);
    for (int k = 1; k < T; ++k) {
      out(k) += v(T + k);
      out(k - 1) -= v(T + k);
    }
    return out;
  };
  const Scalar tolerance = sizeof(Scalar) >= sizeof(double) ? Scalar(1e-7) : Scalar(1e-4);
  Rows az;
  Scalar residual = 0;
  int iteration = 0;
  for (; iteration < max_iterations_; ++iteration) {
    const Vec rhs = sigma_ * u_ - gradient + apply_at(rho_ * z_ - y_);
    const Vec u_tilde = system_inverse_ * rhs;
    apply_a(u_tilde, &az);
    u_ = relaxation_ * u_tilde + (Scalar(1) - relaxation_) * u_;
    const Rows z_relaxed = relaxation_ * az + (Scalar(1) - relaxation_) * z_;
    const Rows z_new = (z_relaxed + y_ / rho_).cwiseMax(lower).cwiseMin(upper);
    y_ += rho_ * (z_relaxed - z_new);
    const Scalar dual_change = rho_ * (z_new - z_).cwiseAbs().maxCoeff();
    z_ = z_new;
    apply_a(u_, &az);
    residual = (az - z_).cwiseAbs().maxCoeff();
    if (residual < tolerance && dual_change < tolerance) {
      ++iteration;
      break;
    }
  }
  if (!u_.allFinite()) {
    warm_ = false;
    solution_.inputs.setConstant(clamp(prev, theta_min_, theta_max_));
    solution_.first_input_rad = solution_.inputs(0);
    return solution_;
  }
  // Sequential clamping: every returned input lies in the box and within step_max of its predecessor. A
  // theta_e[-1] further than step_max outside the box lets the box win in the first step.
  Scalar before = prev;
  for (int k = 0; k < T; ++k) {
    Scalar lo = before - step_max_, hi = before + step_max_;
    lo = lo < theta_min_ ? theta_min_ : lo;
    hi = hi > theta_max_ ? theta_max_ : hi;
    if (lo > hi) lo = hi = clamp(before, theta_min_, theta_max_);
    solution_.inputs(k) = clamp(u_(k), lo, hi);
    before = solution_.inputs(k);
  }
  solution_.first_input_rad = solution_.inputs(0);
  solution_.iterations = iteration;
  solution_.primal_residual = residual;
  warm_ = true;
  return solution_;
}

template class TwoStateMpc<float, 20>;
template class TwoStateMpc<double, 20>;

}  // namespace softjoint::control::baseline
