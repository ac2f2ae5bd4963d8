#pragma once
// The simpler joint-angle Kalman filter of balancing robots: state x = [theta (rad), gyro bias (rad/s)], the
// gyro as the input of the prediction and the accelerometer angle as the measurement.
//   predict: theta += dt (gyro - bias),  P = F P F' + Q,  F = [[1, -dt], [0, 1]],
//            Q = diag(N_g^2 dt, N_b^2 dt)       (the gyro's white noise integrates into theta)
//   update:  z = atan2(-f_x, f_y) = theta + v,  var(v) = (N_a^2 / dt) / g^2 + extra_accel_angle_variance
// It knows nothing of the link acceleration, so it is only right while the joint moves slowly;
// joint_filter.hpp is the filter for fast motion. A gyro reading that is NaN or implausible is replaced by
// the last good one, with the covariance grown by dropout_rate_sigma; a bad accelerometer reading is skipped.
//
// Fixed-size Eigen only, no heap; time is an argument. Instantiated for float (firmware) and double.

#include <Eigen/Core>
#include <cstdint>

#include "softjoint/estimation/filter_common.hpp"
#include "softjoint/estimation/imu_sample.hpp"

namespace softjoint::estimation {

enum TiltIndex : int { kTiltTheta = 0, kTiltBias = 1 };
inline constexpr int kTiltStates = 2;

template <typename Scalar>
struct TiltFilterParams {
  ImuNoiseParams<Scalar> noise;
  SampleGates<Scalar> gates;
  // Extra accelerometer-angle noise (rad, one sigma per sample) to cover link acceleration the filter
  // ignores.
  Scalar extra_accel_angle_sigma_rad = Scalar(0);
  // Uncertainty of the held rate while the gyro reading is refused (rad/s, one sigma).
  Scalar dropout_rate_sigma_rad_per_s = Scalar(1);
  Scalar initial_theta_sigma_rad = Scalar(0.5);
  Scalar initial_bias_sigma_rad_per_s = Scalar(0.1);
};

template <typename Scalar>
FilterParamsStatus validate(const TiltFilterParams<Scalar>& params);

template <typename Scalar>
struct TiltFilterState {
  Eigen::Matrix<Scalar, kTiltStates, 1> x;            // [theta, bias]
  Eigen::Matrix<Scalar, kTiltStates, kTiltStates> P;  // symmetric positive definite
  Scalar last_gyro_rad_per_s;                         // the last accepted gyro reading, held during dropouts
  RejectionCounters rejected;
};

template <typename Scalar>
struct TiltFilterOutput {
  Scalar theta_rad;
  Scalar thetadot_rad_per_s;  // gyro - bias (the held gyro during a dropout)
  Scalar gyro_bias_rad_per_s;
  Scalar theta_sigma_rad;
  std::uint16_t flags;  // StepFlag bits
};

template <typename Scalar>
TiltFilterState<Scalar> tilt_filter_reset(const TiltFilterParams<Scalar>& params, Scalar theta_rad,
                                          Scalar gyro_bias_rad_per_s = Scalar(0));

// params must have passed validate().
template <typename Scalar>
TiltFilterOutput<Scalar> tilt_filter_step(TiltFilterState<Scalar>& state,
                                          const TiltFilterParams<Scalar>& params, const ImuSample& sample,
                                          Scalar dt_s);

}  // namespace softjoint::estimation
