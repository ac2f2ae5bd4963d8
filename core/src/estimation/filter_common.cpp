#include "softjoint/estimation/filter_common.hpp"

#include <cmath>

namespace softjoint::estimation {

const char* to_string(FilterParamsStatus status) {
  switch (status) {
    case FilterParamsStatus::kOk:
      return "ok";
    case FilterParamsStatus::kNonFinite:
      return "a parameter is NaN or infinite";
    case FilterParamsStatus::kNonPositiveGyroNoise:
      return "gyro noise density must be > 0 rad/s/sqrt(Hz)";
    case FilterParamsStatus::kNegativeBiasWalk:
      return "gyro bias random walk must be >= 0 rad/s/sqrt(s)";
    case FilterParamsStatus::kNonPositiveAccelNoise:
      return "accelerometer noise density must be > 0 m/s^2/sqrt(Hz)";
    case FilterParamsStatus::kNegativeProcessNoise:
      return "process noise and unmodelled acceleration terms must be >= 0";
    case FilterParamsStatus::kNegativeLeverArm:
      return "IMU lever arm r must be >= 0 m";
    case FilterParamsStatus::kNonPositiveGravity:
      return "gravity must be > 0 m/s^2";
    case FilterParamsStatus::kNonPositiveGyroLimit:
      return "gyro plausibility limit must be > 0 rad/s";
    case FilterParamsStatus::kNonPositiveAccelTolerance:
      return "accelerometer norm tolerance must be > 0 m/s^2";
    case FilterParamsStatus::kGateTooSmall:
      return "innovation chi-square gate must be >= 1";
    case FilterParamsStatus::kNonPositiveMaxStep:
      return "max_step_s must be > 0 s";
    case FilterParamsStatus::kNonPositiveInitialSigma:
      return "initial standard deviations must be > 0";
    case FilterParamsStatus::kStepTooLongForModel:
      return "max_step_s * (sqrt|a_theta| + |a_thetadot|) must be <= 0.5 for an accurate prediction";
  }
  return "unknown";
}

template <typename Scalar>
FilterParamsStatus validate(const ImuNoiseParams<Scalar>& n) {
  if (!std::isfinite(n.gyro_noise_rad_per_s_per_sqrt_Hz) ||
      !std::isfinite(n.gyro_bias_walk_rad_per_s_per_sqrt_s) ||
      !std::isfinite(n.accel_noise_m_per_s2_per_sqrt_Hz)) {
    return FilterParamsStatus::kNonFinite;
  }
  if (!(n.gyro_noise_rad_per_s_per_sqrt_Hz > Scalar(0))) return FilterParamsStatus::kNonPositiveGyroNoise;
  if (n.gyro_bias_walk_rad_per_s_per_sqrt_s < Scalar(0)) return FilterParamsStatus::kNegativeBiasWalk;
  if (!(n.accel_noise_m_per_s2_per_sqrt_Hz > Scalar(0))) return FilterParamsStatus::kNonPositiveAccelNoise;
  return FilterParamsStatus::kOk;
}

template <typename Scalar>
FilterParamsStatus validate(const SampleGates<Scalar>& g) {
  if (!std::isfinite(g.gyro_limit_rad_per_s) || !std::isfinite(g.accel_norm_tolerance_m_per_s2) ||
      !std::isfinite(g.innovation_gate_chi2) || !std::isfinite(g.max_step_s) ||
      !std::isfinite(g.gravity_m_per_s2)) {
    return FilterParamsStatus::kNonFinite;
  }
  if (!(g.gyro_limit_rad_per_s > Scalar(0))) return FilterParamsStatus::kNonPositiveGyroLimit;
  if (!(g.accel_norm_tolerance_m_per_s2 > Scalar(0))) return FilterParamsStatus::kNonPositiveAccelTolerance;
  if (!(g.innovation_gate_chi2 >= Scalar(1))) return FilterParamsStatus::kGateTooSmall;
  if (!(g.max_step_s > Scalar(0))) return FilterParamsStatus::kNonPositiveMaxStep;
  if (!(g.gravity_m_per_s2 > Scalar(0))) return FilterParamsStatus::kNonPositiveGravity;
  return FilterParamsStatus::kOk;
}

template FilterParamsStatus validate(const ImuNoiseParams<float>&);
template FilterParamsStatus validate(const ImuNoiseParams<double>&);
template FilterParamsStatus validate(const SampleGates<float>&);
template FilterParamsStatus validate(const SampleGates<double>&);

}  // namespace softjoint::estimation
