#include "softjoint/estimation/tilt_filter.hpp"

#include <cmath>

#include "scalar_update.hpp"

namespace softjoint::estimation {
namespace {

template <typename Scalar>
using Mat2 = Eigen::Matrix<Scalar, kTiltStates, kTiltStates>;

template <typename Scalar>
Mat2<Scalar> initial_covariance(const TiltFilterParams<Scalar>& p) {
  Mat2<Scalar> P = Mat2<Scalar>::Zero();
  P(kTiltTheta, kTiltTheta) = p.initial_theta_sigma_rad * p.initial_theta_sigma_rad;
  P(kTiltBias, kTiltBias) = p.initial_bias_sigma_rad_per_s * p.initial_bias_sigma_rad_per_s;
  return P;
}

template <typename Scalar>
TiltFilterOutput<Scalar> output_of(const TiltFilterState<Scalar>& s, std::uint16_t flags) {
  TiltFilterOutput<Scalar> out;
  out.theta_rad = s.x(kTiltTheta);
  out.thetadot_rad_per_s = s.last_gyro_rad_per_s - s.x(kTiltBias);
  out.gyro_bias_rad_per_s = s.x(kTiltBias);
  out.theta_sigma_rad = std::sqrt(s.P(kTiltTheta, kTiltTheta));
  out.flags = flags;
  return out;
}

// Picks the rate that drives the prediction: the reading if plausible, else the last good one.
template <typename Scalar>
std::uint16_t pick_rate(RejectionCounters& rejected, const TiltFilterParams<Scalar>& p, float gyro_raw,
                        Scalar* rate) {
  const Scalar z = static_cast<Scalar>(gyro_raw);
  if (!std::isfinite(z)) {
    ++rejected.gyro_non_finite;
    return kGyroNonFinite;
  }
  if (std::abs(z) > p.gates.gyro_limit_rad_per_s) {
    ++rejected.gyro_out_of_range;
    return kGyroOutOfRange;
  }
  *rate = z;
  return kGyroUsed;
}

template <typename Scalar>
void predict_in_place(detail::Gaussian<Scalar, kTiltStates>& g, const TiltFilterParams<Scalar>& p,
                      Scalar rate, bool gyro_held, Scalar dt) {
  g.x[kTiltTheta] += dt * (rate - g.x[kTiltBias]);
  const Scalar F[2][2] = {{Scalar(1), -dt}, {Scalar(0), Scalar(1)}};
  const Scalar ng = p.noise.gyro_noise_rad_per_s_per_sqrt_Hz;
  const Scalar nb = p.noise.gyro_bias_walk_rad_per_s_per_sqrt_s;
  Scalar q_theta = ng * ng * dt;  // dt^2 times the per-sample gyro variance ng^2 / dt
  if (gyro_held) {
    const Scalar held = p.dropout_rate_sigma_rad_per_s * dt;
    q_theta += held * held;
  }
  const Scalar Q[2][2] = {{q_theta, Scalar(0)}, {Scalar(0), nb * nb * dt}};
  detail::propagate(g.P, F, Q);
}

template <typename Scalar>
std::uint16_t accel_update(detail::Gaussian<Scalar, kTiltStates>& gs, RejectionCounters& rejected,
                           const TiltFilterParams<Scalar>& p, const ImuSample& imu, Scalar dt) {
  const Scalar fx = static_cast<Scalar>(imu.accel_x_m_per_s2);
  const Scalar fy = static_cast<Scalar>(imu.accel_y_m_per_s2);
  if (!std::isfinite(fx) || !std::isfinite(fy)) {
    ++rejected.accel_non_finite;
    return kAccelNonFinite;
  }
  const Scalar g = p.gates.gravity_m_per_s2;
  if (std::abs(std::sqrt(fx * fx + fy * fy) - g) > p.gates.accel_norm_tolerance_m_per_s2) {
    ++rejected.accel_norm_out_of_range;
    return kAccelNormOutOfRange;
  }
  const detail::SparseRow<Scalar, 1> H{1, {kTiltTheta}, {Scalar(1)}};  // the angle alone
  const Scalar nu = detail::wrap_angle(accel_angle_rad(fx, fy) - gs.x[kTiltTheta]);
  const Scalar na = p.noise.accel_noise_m_per_s2_per_sqrt_Hz;
  const Scalar extra = p.extra_accel_angle_sigma_rad;
  const Scalar var = na * na / (dt * g * g) + extra * extra;
  switch (detail::scalar_update(gs, H, nu, var, p.gates.innovation_gate_chi2)) {
    case detail::UpdateResult::kApplied:
      return kAccelUsed;
    case detail::UpdateResult::kGated:
      ++rejected.accel_gated;
      return kAccelGated;
    case detail::UpdateResult::kDegenerate:
      return 0;  // P is broken; the health check repairs it
  }
  return 0;
}

}  // namespace

template <typename Scalar>
FilterParamsStatus validate(const TiltFilterParams<Scalar>& p) {
  FilterParamsStatus status = validate(p.noise);
  if (status != FilterParamsStatus::kOk) return status;
  status = validate(p.gates);
  if (status != FilterParamsStatus::kOk) return status;
  if (!std::isfinite(p.extra_accel_angle_sigma_rad) || !std::isfinite(p.dropout_rate_sigma_rad_per_s) ||
      !std::isfinite(p.initial_theta_sigma_rad) || !std::isfinite(p.initial_bias_sigma_rad_per_s)) {
    return FilterParamsStatus::kNonFinite;
  }
  if (p.extra_accel_angle_sigma_rad < Scalar(0) || p.dropout_rate_sigma_rad_per_s < Scalar(0)) {
    return FilterParamsStatus::kNegativeProcessNoise;
  }
  if (!(p.initial_theta_sigma_rad > Scalar(0)) || !(p.initial_bias_sigma_rad_per_s > Scalar(0))) {
    return FilterParamsStatus::kNonPositiveInitialSigma;
  }
  return FilterParamsStatus::kOk;
}

template <typename Scalar>
TiltFilterState<Scalar> tilt_filter_reset(const TiltFilterParams<Scalar>& params, Scalar theta_rad,
                                          Scalar gyro_bias_rad_per_s) {
  TiltFilterState<Scalar> s;
  s.x << theta_rad, gyro_bias_rad_per_s;
  s.P = initial_covariance(params);
  s.last_gyro_rad_per_s = gyro_bias_rad_per_s;  // until a reading arrives: at rest
  s.rejected = RejectionCounters{};
  return s;
}

template <typename Scalar>
TiltFilterOutput<Scalar> tilt_filter_step(TiltFilterState<Scalar>& state,
                                          const TiltFilterParams<Scalar>& params, const ImuSample& sample,
                                          Scalar dt_s) {
  if (!detail::step_acceptable(dt_s, params.gates.max_step_s)) {
    ++state.rejected.bad_step;
    return output_of(state, kStepSkipped);
  }
  Scalar rate = state.last_gyro_rad_per_s;
  std::uint16_t flags = pick_rate(state.rejected, params, sample.gyro_z_rad_per_s, &rate);
  detail::Gaussian<Scalar, kTiltStates> g = detail::load(state.x, state.P);
  predict_in_place(g, params, rate, (flags & kGyroUsed) == 0, dt_s);
  flags = static_cast<std::uint16_t>(flags | accel_update(g, state.rejected, params, sample, dt_s));
  // Belt and braces: Joseph updates keep P definite, but a corrupted state handed in must not propagate.
  if (detail::healthy(g) && std::isfinite(rate)) {
    detail::store(g, state.x, state.P);
    state.last_gyro_rad_per_s = rate;
  } else {
    if (!state.x.allFinite()) state.x.setZero();
    if (!std::isfinite(state.last_gyro_rad_per_s)) state.last_gyro_rad_per_s = Scalar(0);
    state.P = initial_covariance(params);
    ++state.rejected.covariance_repairs;
    flags = static_cast<std::uint16_t>(flags | kCovarianceRepaired);
  }
  return output_of(state, flags);
}

#define SOFTJOINT_INSTANTIATE_TILT_FILTER(S)                                                     \
  template FilterParamsStatus validate(const TiltFilterParams<S>&);                              \
  template TiltFilterState<S> tilt_filter_reset(const TiltFilterParams<S>&, S, S);               \
  template TiltFilterOutput<S> tilt_filter_step(TiltFilterState<S>&, const TiltFilterParams<S>&, \
                                                const ImuSample&, S);
SOFTJOINT_INSTANTIATE_TILT_FILTER(float)
SOFTJOINT_INSTANTIATE_TILT_FILTER(double)
#undef SOFTJOINT_INSTANTIATE_TILT_FILTER

}  // namespace softjoint::estimation
