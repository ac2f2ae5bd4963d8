#pragma once
// Pieces shared by the two joint-angle filters (tilt_filter.hpp: [theta, gyro bias]; joint_filter.hpp:
// [theta, thetadot, gyro bias]): IMU noise parameters, the plausibility gates, why a sample was rejected, and
// the per-reason rejection counters kept in each filter's state.
//
// Noise densities are continuous-time, as on a datasheet. A white-noise density N sampled every dt seconds
// has the per-sample standard deviation N / sqrt(dt); the filters and the tests' simulators both use that
// convention.

#include <cstdint>

namespace softjoint::estimation {

// Why a parameter set was refused. to_string() gives the human-readable reason.
enum class FilterParamsStatus {
  kOk,
  kNonFinite,                  // a parameter is NaN or infinite
  kNonPositiveGyroNoise,       // the gyro noise density must be > 0
  kNegativeBiasWalk,           // the bias random walk density must be >= 0
  kNonPositiveAccelNoise,      // the accelerometer noise density must be > 0
  kNegativeProcessNoise,       // thetaddot process noise / unmodelled acceleration terms must be >= 0
  kNegativeLeverArm,           // r must be >= 0 m
  kNonPositiveGravity,         // g must be > 0
  kNonPositiveGyroLimit,       // |gyro| plausibility limit must be > 0
  kNonPositiveAccelTolerance,  // | |f| - g | tolerance must be > 0
  kGateTooSmall,               // chi-square gate must be >= 1 (below that good samples are refused)
  kNonPositiveMaxStep,         // the largest accepted dt must be > 0
  kNonPositiveInitialSigma,    // initial standard deviations must be > 0 (the covariance must start definite)
  kStepTooLongForModel,        // max_step_s * (sqrt|a_theta| + |a_thetadot|) > 0.5: the prediction's
                               // second-order expansion of exp(A dt) would be inaccurate
};

const char* to_string(FilterParamsStatus status);

template <typename Scalar>
struct ImuNoiseParams {
  // Gyro white noise (angle random walk). PLANT.md: 0.005-0.015 deg/s/sqrt(Hz); 0.01 deg/s/sqrt(Hz) here.
  Scalar gyro_noise_rad_per_s_per_sqrt_Hz = Scalar(1.745e-4);
  // Gyro bias random walk: the bias drifts by this many rad/s after one second, one sigma.
  Scalar gyro_bias_walk_rad_per_s_per_sqrt_s = Scalar(1e-4);
  // Accelerometer white noise per axis. PLANT.md: 120-400 ug/sqrt(Hz); the worst case, 400 ug, here.
  Scalar accel_noise_m_per_s2_per_sqrt_Hz = Scalar(3.92e-3);
};

template <typename Scalar>
struct SampleGates {
  // A gyro reading beyond this is a fault, not motion (the joint cannot turn faster than a few rad/s; MEMS
  // gyros saturate near 35 rad/s = 2000 deg/s).
  Scalar gyro_limit_rad_per_s = Scalar(20);
  // The specific force, with the known link acceleration removed, must have the length of g within this.
  Scalar accel_norm_tolerance_m_per_s2 = Scalar(3);
  // Innovation gate on nu^2 / S (1 degree of freedom). 16 = 4 sigma: a good sample is refused with p = 6e-5.
  Scalar innovation_gate_chi2 = Scalar(16);
  // Steps longer than this (or <= 0, or NaN) are refused: the prediction would not be trustworthy. At 1 kHz
  // a 20 ms step means 19 lost samples.
  Scalar max_step_s = Scalar(0.02);
  Scalar gravity_m_per_s2 = Scalar(9.80665);
};

// Validation of the two shared blocks; each filter's validate() calls these first.
template <typename Scalar>
FilterParamsStatus validate(const ImuNoiseParams<Scalar>& noise);
template <typename Scalar>
FilterParamsStatus validate(const SampleGates<Scalar>& gates);

// How often each reason for refusing data has occurred since the filter was reset. Nothing refused ever
// reaches the estimate or the covariance.
struct RejectionCounters {
  std::uint32_t bad_step = 0;  // dt <= 0, > max_step_s or NaN, or a NaN model input: step skipped
  std::uint32_t gyro_non_finite = 0;
  std::uint32_t gyro_out_of_range = 0;  // |gyro| > gyro_limit_rad_per_s
  std::uint32_t gyro_gated = 0;         // gyro innovation beyond the chi-square gate (3-state filter only)
  std::uint32_t accel_non_finite = 0;
  std::uint32_t accel_norm_out_of_range = 0;
  std::uint32_t accel_gated = 0;  // accelerometer-angle innovation beyond the chi-square gate
  std::uint32_t covariance_repairs =
      0;  // the covariance lost definiteness and was reset to its initial value
  std::uint32_t gate_lockout_recoveries = 0;  // the covariance was reopened after a run of gated samples
};

// What happened in one step(); bits of StepOutput::flags.
enum StepFlag : std::uint16_t {
  kStepSkipped = 1u << 0,  // bad dt or model input: nothing changed
  kGyroUsed = 1u << 1,     // the gyro reading entered the estimate
  kAccelUsed = 1u << 2,    // the accelerometer angle entered the estimate
  kGyroNonFinite = 1u << 3,
  kGyroOutOfRange = 1u << 4,
  kGyroGated = 1u << 5,
  kAccelNonFinite = 1u << 6,
  kAccelNormOutOfRange = 1u << 7,
  kAccelGated = 1u << 8,
  kCovarianceRepaired = 1u << 9,
};

}  // namespace softjoint::estimation
