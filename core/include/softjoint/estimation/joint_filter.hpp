#pragma once
// Extended Kalman filter for the joint angle with the joint model in the prediction.
//
// State x = [theta (rad), thetadot (rad/s), gyro bias (rad/s), disturbance d (rad),
//            unmodelled acceleration a_u (rad/s^2), accelerometer bias b_x, b_y (m/s^2)]  (JointIndex below).
// Process model (continuous time):
//   thetadot' = thetaddot = a_theta theta + a_thetadot thetadot + a_d d + drive + a_u + w,  w white, density q_a
//   bias'     = w_b,                                                          w_b white, density q_b
//   d'        = w_d,                                                          w_d white, density q_d
//   a_u'      = -a_u / tau_u + w_u,                                           w_u white, density q_u
//   b_x', b_y' = w_f,                                                         w_f white, density q_f
// Two disturbances on two time scales. a_u is fast and returns to zero (a first-order Gauss-Markov process):
// it follows what the linear model gets wrong in motion (on the reference plant the identified plane's dynamics
// are several times slower than the joint's), measured by the gyro's rate of change, so that the link
// acceleration removed from the accelerometer is the real one and the gyro bias is not dragged by model
// error. Without a joint model (all a_* zero) it is the classic constant-acceleration kinematic filter.
// The accelerometer's own bias (PLANT.md: up to 50 mg, i.e. up to 3 deg of apparent tilt) is estimated too: it
// is fixed in the sensor frame while gravity turns with the joint, which the gyro measures: a turn makes both of
// its components observable; at a single pose it cannot be told from a tilt and stays at its prior.
// d is the unmeasured disturbance of offset-free control (Muske and Badgwell 2002, Pannocchia and Rawlings
// 2003): for the equilibrium-plane model it is an equilibrium-angle offset, theta_e = alpha_1 + alpha_2 P_0 +
// alpha_3 P_1 + d, so a_d = K_s / I. It collects what the linear plane gets wrong at rest (curvature, the
// hysteresis branch, gravity, a sustained external torque) so that the model's error no longer pulls the angle
// estimate, and the MPC removes it (core/joint). It is detectable: at rest thetaddot = 0 ties d to theta,
// which the accelerometer measures, and in motion the gyro's rate of change measures a_d d directly. With
// a_d = 0 (no joint model) d does not enter the dynamics, is not estimated and stays at zero.
// a_theta and a_thetadot are the model's A-row coefficients (params); drive is the state-independent part of
// the model's thetaddot, passed in every step (see model_coupling.hpp: for the paper's model a_theta = 0,
// a_thetadot = -K_d/I and drive = K_s (alpha_2 (P_D0 - P_0) + alpha_3 (P_D1 - P_1)) / I). With everything
// zero it is a constant-velocity filter that predicts no link acceleration at all: then, in fast motion, it
// is no better than the 2-state filter (tilt_filter.hpp) and often worse (1-4 deg RMS on 1 Hz, 30 deg sines
// in the tests' plant, where the 2-state filter's gate shuts the corrupted accelerometer out). Give it the
// model. Its value is the model: with one 10 % off in natural frequency and 20 % in damping it stays within
// 0.1-0.33 deg RMS on the same motions (tests/unit/estimation/joint_filter_motion_test.cpp).
// Measurements, in this order every step:
//   gyro:          z = thetadot + bias + v_g
//   accelerometer: the vector, one scalar update per sensor axis,
//                  f_x = -g sin theta + r thetaddot(x) + b_x,  f_y = g cos theta - r thetadot^2 + b_y,
//                  i.e. the link acceleration predicted from the filter's own state and the model; not the
//                  angle atan2(-f_x, f_y), which discards the norm and with it the tangential bias b_x (a
//                  symmetric swing shows it as the same tilt at both ends; the norm differs by 2 b_x sin theta).
//                  The tangential axis's variance is the noise plus r^2 times the link acceleration the model
//                  may miss: sigma_e^2 = unmodelled_accel^2
//                            + (unmodelled_accel_fraction * (|a_theta theta + drive| + |a_thetadot
//                            thetadot|))^2:
//                  a relative error in the model's coefficients scales its terms, which nearly cancel in slow
//                  motion, so the net thetaddot would understate it. The radial axis's is the noise plus
//                  (centripetal_error_fraction r thetadot^2)^2.
// Updates are scalar and sequential, in Joseph form and symmetrized, so no matrix is ever inverted.
//
// Fixed-size Eigen only, no heap; time is an argument. Instantiated for float (firmware) and double.

#include <Eigen/Core>
#include <cstdint>

#include "softjoint/estimation/filter_common.hpp"
#include "softjoint/estimation/imu_sample.hpp"

namespace softjoint::estimation {

enum JointIndex : int {
  kJointTheta = 0,
  kJointThetaDot = 1,
  kJointBias = 2,
  kJointDisturbance = 3,
  kJointUnmodelledAccel = 4,
  kJointAccelBiasX = 5,
  kJointAccelBiasY = 6,
};
inline constexpr int kJointStates = 7;

template <typename Scalar>
struct JointFilterParams {
  ImuNoiseParams<Scalar> noise;
  SampleGates<Scalar> gates;
  // White thetaddot disturbance: what the joint model does not predict (torque errors, hysteresis, friction).
  Scalar accel_process_noise_rad_per_s2_per_sqrt_Hz = Scalar(2);
  // Per-sample link acceleration the model misses, as seen by the accelerometer (standard deviations).
  Scalar unmodelled_accel_rad_per_s2 = Scalar(1);
  // Relative error of the model's terms, dimensionless: of |a_theta theta + drive| + |a_thetadot thetadot|.
  Scalar unmodelled_accel_fraction = Scalar(0.1);
  // Relative error of the centripetal term r thetadot^2 on the accelerometer's radial axis, dimensionless. 1
  // (the default) trusts that axis only where the term is small against the noise: at rest and in slow motion,
  // which is where it tells the bias apart from the angle.
  Scalar centripetal_error_fraction = Scalar(1);
  // The accelerometer's bias is learned only while the joint turns slower than this (rad/s): in faster motion
  // the model's link-acceleration errors would pass for a bias and stay. Its gain is held at zero then (the
  // bias's uncertainty still counts).
  Scalar accel_bias_learning_max_rate_rad_per_s = Scalar(0.05);
  // Gate lock-out recovery: after this many steps in a row in which the gate refused the gyro or the
  // accelerometer, the covariance is reopened to its initial value (the estimate is kept), so that an estimate
  // which drifted outside its own confidence can be pulled back. 0 (the default) disables it: on the reference
  // plant a 200-step recovery made fig7/fig8 worse (8.8 and 15.6 deg against 5.5 and 5.4 deg), because it also
  // reopens during long fast motions and accepts the corrupted accelerometer.
  std::uint32_t gate_lockout_steps = 0;
  // IMU distance from the joint axis (PLANT.md: 0.3 m).
  Scalar lever_arm_m = Scalar(0.3);
  // The model's thetaddot row: d thetaddot / d theta (1/s^2) and d thetaddot / d thetadot (1/s).
  Scalar accel_from_theta_per_s2 = Scalar(0);
  Scalar accel_from_thetadot_per_s = Scalar(0);
  // d thetaddot / d d (1/s^2): how the disturbance enters the acceleration; 0 switches the disturbance off.
  Scalar accel_from_disturbance_per_s2 = Scalar(0);
  // Random walk of d (rad/sqrt(s)): sets how fast the disturbance estimate follows a change (its time constant
  // is roughly sigma_theta_at_rest / (q_d)); too fast and transient model errors leak into it.
  Scalar disturbance_walk_rad_per_sqrt_s = Scalar(0.02);
  // The fast unmodelled acceleration a_u: its random-walk density (rad/s^2/sqrt(s)) and its time constant (s).
  // The density is a jerk budget: 100 rad/s^2 built up within about 50 ms is 100 / sqrt(0.05) = 450.
  Scalar unmodelled_accel_walk_rad_per_s2_per_sqrt_s = Scalar(300);
  Scalar unmodelled_accel_time_constant_s = Scalar(0.05);
  // Random walk of the angle itself (rad/sqrt(s)): kinematic errors the gyro integration carries (scale factor,
  // quantisation). With the model in the accelerometer's prediction the accelerometer sees theta - d about 14
  // times more strongly than theta alone, so without this the estimate corrects a pure angle error only over
  // many seconds; 0 leaves it out.
  Scalar angle_walk_rad_per_sqrt_s = Scalar(0);
  // Innovation gate of the gyro alone (chi-square, 1 dof); <= 0 uses gates.innovation_gate_chi2. The gyro is the
  // filter's motion sensor with the least noise: a large gyro innovation means the model's prediction is off
  // (a torque impulse drives thetaddot far beyond what a_u can follow within a few ms), which is exactly when the
  // gyro must be believed; refusing it then lets the estimate coast away on the wrong model.
  Scalar gyro_innovation_gate_chi2 = Scalar(0);
  // Accelerometer bias: prior spread per axis and random walk. 0.2 m/s^2 is PLANT.md's 20 mg.
  Scalar initial_accel_bias_sigma_m_per_s2 = Scalar(0.2);
  Scalar accel_bias_walk_m_per_s2_per_sqrt_s = Scalar(1e-4);
  // Initial standard deviations (reset()).
  Scalar initial_theta_sigma_rad = Scalar(0.5);
  Scalar initial_thetadot_sigma_rad_per_s = Scalar(1);
  Scalar initial_bias_sigma_rad_per_s = Scalar(0.1);  // 5.7 deg/s: PLANT.md's bias "up to a few deg/s"
  Scalar initial_disturbance_sigma_rad = Scalar(0.1);  // a few degrees: the plane's typical error
};

template <typename Scalar>
FilterParamsStatus validate(const JointFilterParams<Scalar>& params);

template <typename Scalar>
struct JointFilterState {
  Eigen::Matrix<Scalar, kJointStates, 1> x;             // [theta, thetadot, bias, d, a_u, b_x, b_y]
  Eigen::Matrix<Scalar, kJointStates, kJointStates> P;  // covariance, symmetric positive definite
  RejectionCounters rejected;
  std::uint32_t consecutive_refusals = 0;  // IMU steps in a row whose gyro or accelerometer was gated out
};

template <typename Scalar>
struct JointFilterInput {
  ImuSample imu;
  Scalar drive_rad_per_s2 = Scalar(0);  // state-independent part of the model's thetaddot
};

template <typename Scalar>
struct JointFilterOutput {
  Scalar theta_rad;
  Scalar thetadot_rad_per_s;
  Scalar gyro_bias_rad_per_s;
  Scalar disturbance_rad;
  Scalar unmodelled_accel_rad_per_s2;
  Scalar accel_bias_x_m_per_s2;
  Scalar accel_bias_y_m_per_s2;
  Scalar theta_sigma_rad;  // sqrt(P(theta, theta)) after the step
  std::uint16_t flags;     // StepFlag bits
};

// A filter state at the given estimate with the params' initial covariance and zeroed counters.
template <typename Scalar>
JointFilterState<Scalar> joint_filter_reset(const JointFilterParams<Scalar>& params, Scalar theta_rad,
                                            Scalar thetadot_rad_per_s = Scalar(0),
                                            Scalar gyro_bias_rad_per_s = Scalar(0));

// Time update only (no IMU sample arrived): propagates x and P over dt_s. Returns false, changing nothing, if
// dt_s or drive is not acceptable. params must have passed validate().
template <typename Scalar>
bool joint_filter_predict(JointFilterState<Scalar>& state, const JointFilterParams<Scalar>& params,
                          Scalar drive_rad_per_s2, Scalar dt_s);

// One full step: predict over dt_s, then the gyro and accelerometer updates, each skipped (and counted) if
// the sample is non-finite, implausible or beyond the innovation gate. params must have passed validate().
template <typename Scalar>
JointFilterOutput<Scalar> joint_filter_step(JointFilterState<Scalar>& state,
                                            const JointFilterParams<Scalar>& params,
                                            const JointFilterInput<Scalar>& input, Scalar dt_s);

}  // namespace softjoint::estimation
