#pragma once
// Runs the filters over a synthetic run and collects their errors against the truth (test code).

#include <Eigen/Cholesky>
#include <vector>

#include "softjoint/estimation/joint_filter.hpp"
#include "softjoint/estimation/tilt_filter.hpp"
#include "synthetic_joint.hpp"
#include "test_support.hpp"

namespace softjoint::estimation::synth {

struct Trace {
  std::vector<double> theta_error_rad;
  std::vector<double> bias_error_rad_per_s;
  std::vector<double> theta_sigma_rad;
  RejectionCounters rejected;
  int covariance_not_spd = 0;  // checks (every 50th step) where P was not exactly symmetric or not definite
};

template <typename Matrix>
bool symmetric_positive_definite(const Matrix& P) {
  if (!(P - P.transpose()).isZero(0)) return false;
  Eigen::LLT<Matrix> llt(P);
  return llt.info() == Eigen::Success;
}

// The filter's parameters for the simulated sensors, with the model the caller believes in.
template <typename Scalar>
JointFilterParams<Scalar> matched_joint_params(const ImuNoise& noise, const ModelView& view) {
  JointFilterParams<Scalar> p;
  p.noise.gyro_noise_rad_per_s_per_sqrt_Hz = static_cast<Scalar>(noise.gyro_noise_rad_per_s_per_sqrt_Hz);
  p.noise.gyro_bias_walk_rad_per_s_per_sqrt_s =
      static_cast<Scalar>(noise.gyro_bias_walk_rad_per_s_per_sqrt_s);
  p.noise.accel_noise_m_per_s2_per_sqrt_Hz = static_cast<Scalar>(noise.accel_noise_m_per_s2_per_sqrt_Hz);
  p.lever_arm_m = static_cast<Scalar>(noise.lever_arm_m);
  const double wn = view.natural_frequency_rad_per_s;
  p.accel_from_theta_per_s2 = static_cast<Scalar>(-wn * wn);
  p.accel_from_thetadot_per_s = static_cast<Scalar>(-2.0 * view.damping_ratio * wn);
  p.gates.max_step_s = Scalar(0.005);
  return p;
}

template <typename Scalar>
TiltFilterParams<Scalar> matched_tilt_params(const ImuNoise& noise) {
  TiltFilterParams<Scalar> p;
  p.noise.gyro_noise_rad_per_s_per_sqrt_Hz = static_cast<Scalar>(noise.gyro_noise_rad_per_s_per_sqrt_Hz);
  p.noise.gyro_bias_walk_rad_per_s_per_sqrt_s =
      static_cast<Scalar>(noise.gyro_bias_walk_rad_per_s_per_sqrt_s);
  p.noise.accel_noise_m_per_s2_per_sqrt_Hz = static_cast<Scalar>(noise.accel_noise_m_per_s2_per_sqrt_Hz);
  return p;
}

// Both filters start where the first accelerometer sample says, at rest, with zero bias.
template <typename Scalar>
Trace run_joint_filter(const SimRun& run, const std::vector<double>& drive,
                       const JointFilterParams<Scalar>& params) {
  Trace t;
  const ImuSample& first = run.imu.front();
  auto s = joint_filter_reset(params, accel_angle_rad(static_cast<Scalar>(first.accel_x_m_per_s2),
                                                      static_cast<Scalar>(first.accel_y_m_per_s2)));
  const auto dt = static_cast<Scalar>(run.dt_s);
  for (std::size_t k = 0; k < run.imu.size(); ++k) {
    JointFilterInput<Scalar> in;
    in.imu = run.imu[k];
    in.drive_rad_per_s2 = static_cast<Scalar>(drive[k]);
    JointFilterOutput<Scalar> out;
    {
      NoEigenMalloc guard;
      out = joint_filter_step(s, params, in, dt);
    }
    t.theta_error_rad.push_back(static_cast<double>(out.theta_rad) - run.truth[k].theta_rad);
    t.bias_error_rad_per_s.push_back(static_cast<double>(out.gyro_bias_rad_per_s) -
                                     run.truth[k].gyro_bias_rad_per_s);
    t.theta_sigma_rad.push_back(static_cast<double>(out.theta_sigma_rad));
    if (k % 50 == 0 && !symmetric_positive_definite(s.P)) ++t.covariance_not_spd;
  }
  t.rejected = s.rejected;
  return t;
}

template <typename Scalar>
Trace run_tilt_filter(const SimRun& run, const TiltFilterParams<Scalar>& params) {
  Trace t;
  const ImuSample& first = run.imu.front();
  auto s = tilt_filter_reset(params, accel_angle_rad(static_cast<Scalar>(first.accel_x_m_per_s2),
                                                     static_cast<Scalar>(first.accel_y_m_per_s2)));
  const auto dt = static_cast<Scalar>(run.dt_s);
  for (std::size_t k = 0; k < run.imu.size(); ++k) {
    TiltFilterOutput<Scalar> out;
    {
      NoEigenMalloc guard;
      out = tilt_filter_step(s, params, run.imu[k], dt);
    }
    t.theta_error_rad.push_back(static_cast<double>(out.theta_rad) - run.truth[k].theta_rad);
    t.bias_error_rad_per_s.push_back(static_cast<double>(out.gyro_bias_rad_per_s) -
                                     run.truth[k].gyro_bias_rad_per_s);
    t.theta_sigma_rad.push_back(static_cast<double>(out.theta_sigma_rad));
    if (k % 50 == 0 && !symmetric_positive_definite(s.P)) ++t.covariance_not_spd;
  }
  t.rejected = s.rejected;
  return t;
}

}  // namespace softjoint::estimation::synth
