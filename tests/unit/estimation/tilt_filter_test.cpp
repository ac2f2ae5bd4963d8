// The 2-state [theta, bias] filter: hand-computed step, parameter checks, dropouts and refusals, bias
// learning.
#include "softjoint/estimation/tilt_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "test_support.hpp"

namespace softjoint::estimation {
namespace {

using synth::kDeg;
using synth::NoEigenMalloc;
constexpr double kG = 9.80665;

TiltFilterParams<double> paper_params() {
  TiltFilterParams<double> p;
  p.noise.gyro_noise_rad_per_s_per_sqrt_Hz = 0.01;
  p.noise.gyro_bias_walk_rad_per_s_per_sqrt_s = 0.001;
  p.noise.accel_noise_m_per_s2_per_sqrt_Hz = 0.02;
  p.extra_accel_angle_sigma_rad = 0.01;
  p.dropout_rate_sigma_rad_per_s = 1.0;
  p.initial_theta_sigma_rad = 0.1;
  p.initial_bias_sigma_rad_per_s = 0.05;
  return p;
}

ImuSample at_rest(double theta, double gyro = 0.0) {
  return {static_cast<float>(gyro), static_cast<float>(-kG * std::sin(theta)),
          static_cast<float>(kG * std::cos(theta))};
}

TEST(TiltFilterParams, DefaultsValidAndBadValuesNamed) {
  EXPECT_EQ(validate(TiltFilterParams<double>{}), FilterParamsStatus::kOk);
  EXPECT_EQ(validate(TiltFilterParams<float>{}), FilterParamsStatus::kOk);
  auto with = [](auto mutate) {
    TiltFilterParams<double> p = paper_params();
    mutate(p);
    return validate(p);
  };
  using P = TiltFilterParams<double>;
  EXPECT_EQ(with([](P& p) { p.extra_accel_angle_sigma_rad = std::nan(""); }), FilterParamsStatus::kNonFinite);
  EXPECT_EQ(with([](P& p) { p.noise.accel_noise_m_per_s2_per_sqrt_Hz = -1.0; }),
            FilterParamsStatus::kNonPositiveAccelNoise);
  EXPECT_EQ(with([](P& p) { p.dropout_rate_sigma_rad_per_s = -1.0; }),
            FilterParamsStatus::kNegativeProcessNoise);
  EXPECT_EQ(with([](P& p) { p.initial_theta_sigma_rad = 0.0; }),
            FilterParamsStatus::kNonPositiveInitialSigma);
  EXPECT_EQ(with([](P& p) { p.gates.innovation_gate_chi2 = 0.0; }), FilterParamsStatus::kGateTooSmall);
}

// From x = [0.1, 0.02], P = diag(0.01, 0.0025), gyro 0.5 rad/s over dt = 0.01 s:
//   theta = 0.1 + 0.01 (0.5 - 0.02) = 0.1048
//   P00 = 0.01 + dt^2 0.0025 + N_g^2 dt = 0.01 + 2.5e-7 + 1e-6 = 0.01000125
//   P01 = -dt 0.0025 = -2.5e-5,  P11 = 0.0025 + N_b^2 dt = 0.00250001
// then the accelerometer angle atan2(0.95, 9.70) with variance N_a^2 / (dt g^2) + 0.01^2.
TEST(TiltFilter, StepMatchesHandComputation) {
  const auto p = paper_params();
  auto s = tilt_filter_reset(p, 0.1, 0.02);
  const ImuSample sample{0.5f, -0.95f, 9.70f};
  TiltFilterOutput<double> out{};
  {
    NoEigenMalloc guard;
    out = tilt_filter_step(s, p, sample, 0.01);
  }
  EXPECT_EQ(out.flags, kGyroUsed | kAccelUsed);
  const double theta = 0.1 + 0.01 * (static_cast<double>(0.5f) - 0.02);
  const double p00 = 0.01000125, p01 = -2.5e-5, p11 = 0.00250001;
  const double r = 0.02 * 0.02 / (0.01 * kG * kG) + 0.01 * 0.01;
  const double S = p00 + r;
  const double k0 = p00 / S, k1 = p01 / S;
  const double nu = std::atan2(static_cast<double>(0.95f), static_cast<double>(9.70f)) - theta;
  EXPECT_NEAR(s.x(0), theta + k0 * nu, 1e-12);
  EXPECT_NEAR(s.x(1), 0.02 + k1 * nu, 1e-12);
  EXPECT_NEAR(s.P(0, 0), p00 - k0 * S * k0, 1e-14);
  EXPECT_NEAR(s.P(0, 1), p01 - k0 * S * k1, 1e-14);
  EXPECT_NEAR(s.P(1, 1), p11 - k1 * S * k1, 1e-14);
  EXPECT_EQ(s.P(0, 1), s.P(1, 0));
  EXPECT_DOUBLE_EQ(out.theta_rad, s.x(0));
  EXPECT_DOUBLE_EQ(out.thetadot_rad_per_s, static_cast<double>(0.5f) - s.x(1));
  EXPECT_DOUBLE_EQ(out.theta_sigma_rad, std::sqrt(s.P(0, 0)));
}

TEST(TiltFilterRejection, GyroDropoutHoldsTheLastRateWithGrownUncertainty) {
  const auto p = paper_params();
  auto s = tilt_filter_reset(p, 0.1, 0.02);
  ImuSample no_accel = at_rest(0.1, 0.5);
  no_accel.accel_x_m_per_s2 = std::numeric_limits<float>::quiet_NaN();
  tilt_filter_step(s, p, no_accel, 0.01);  // a good gyro reading, held below
  const auto before = s;
  const float bad_gyro[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                            25.0f};
  for (float g : bad_gyro) {
    auto t = before;
    ImuSample sample = no_accel;
    sample.gyro_z_rad_per_s = g;
    const auto out = tilt_filter_step(t, p, sample, 0.01);
    EXPECT_EQ(out.flags & kGyroUsed, 0);
    EXPECT_NEAR(t.x(0), before.x(0) + 0.01 * (static_cast<double>(0.5f) - before.x(1)), 1e-15);
    const double grown = before.P(0, 0) - 2 * 0.01 * before.P(0, 1) + 1e-4 * before.P(1, 1) +
                         0.01 * 0.01 * 0.01 + (1.0 * 0.01) * (1.0 * 0.01);
    EXPECT_NEAR(t.P(0, 0), grown, 1e-15);
    EXPECT_TRUE(t.x.allFinite());
  }
  auto t = before;
  ImuSample nan_gyro = no_accel;
  nan_gyro.gyro_z_rad_per_s = std::numeric_limits<float>::quiet_NaN();
  tilt_filter_step(t, p, nan_gyro, 0.01);
  nan_gyro.gyro_z_rad_per_s = 25.0f;
  tilt_filter_step(t, p, nan_gyro, 0.01);
  EXPECT_EQ(t.rejected.gyro_non_finite, 1u);
  EXPECT_EQ(t.rejected.gyro_out_of_range, 1u);
  EXPECT_EQ(t.rejected.accel_non_finite, 3u);
}

TEST(TiltFilterRejection, BadAccelerometerAndBadStepsChangeOnlyWhatTheyShould) {
  const TiltFilterParams<double> p;
  auto s = tilt_filter_reset(p, 0.3);
  for (int k = 0; k < 2000; ++k) tilt_filter_step(s, p, at_rest(0.3), 0.001);
  const auto settled = s;
  // Prediction only (gyro 0, bias estimate ~0): what a refused accelerometer sample must leave.
  auto predicted_only = settled;
  ImuSample nan_accel = at_rest(0.3);
  nan_accel.accel_y_m_per_s2 = std::numeric_limits<float>::quiet_NaN();
  tilt_filter_step(predicted_only, p, nan_accel, 0.001);

  auto t = settled;
  ImuSample knock = at_rest(0.3);
  knock.accel_x_m_per_s2 *= 3.0f;
  knock.accel_y_m_per_s2 *= 3.0f;
  EXPECT_EQ(tilt_filter_step(t, p, knock, 0.001).flags, kGyroUsed | kAccelNormOutOfRange);
  EXPECT_EQ(t.x, predicted_only.x);
  EXPECT_EQ(t.P, predicted_only.P);
  EXPECT_EQ(t.rejected.accel_norm_out_of_range, 1u);

  auto u = settled;
  EXPECT_EQ(tilt_filter_step(u, p, at_rest(0.3 + 20.0 * kDeg), 0.001).flags, kGyroUsed | kAccelGated);
  EXPECT_EQ(u.x, predicted_only.x);
  EXPECT_EQ(u.rejected.accel_gated, 1u);

  auto v = settled;
  EXPECT_EQ(tilt_filter_step(v, p, at_rest(0.3), std::nan("")).flags, kStepSkipped);
  EXPECT_EQ(tilt_filter_step(v, p, at_rest(0.3), 0.0).flags, kStepSkipped);
  EXPECT_EQ(v.x, settled.x);
  EXPECT_EQ(v.P, settled.P);
  EXPECT_EQ(v.rejected.bad_step, 2u);

  auto w = settled;
  w.P(1, 1) = std::nan("");
  EXPECT_TRUE(tilt_filter_step(w, p, at_rest(0.3), 0.001).flags & kCovarianceRepaired);
  EXPECT_EQ(w.x, settled.x);
  EXPECT_EQ(w.P, tilt_filter_reset(p, 0.0).P);
  EXPECT_EQ(w.rejected.covariance_repairs, 1u);
}

// At rest the 2-state filter is the right tool: a 3 deg/s bias is learned and the angle held.
TEST(TiltFilter, LearnsTheBiasAtRest) {
  const TiltFilterParams<float> p;  // float, as on the firmware
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double bias = 3.0 * kDeg, theta = -0.4;
  const double gyro_sigma = 1.745e-4 / std::sqrt(0.001), accel_sigma = 3.92e-3 / std::sqrt(0.001);
  auto s = tilt_filter_reset(p, 0.0f);
  double worst_theta = 0.0;
  for (int k = 0; k < 5000; ++k) {
    const ImuSample imu{static_cast<float>(bias + gyro_sigma * normal(rng)),
                        static_cast<float>(-kG * std::sin(theta) + accel_sigma * normal(rng)),
                        static_cast<float>(kG * std::cos(theta) + accel_sigma * normal(rng))};
    const auto out = tilt_filter_step(s, p, imu, 0.001f);
    if (k >= 3000)
      worst_theta = std::fmax(worst_theta, std::fabs(static_cast<double>(out.theta_rad) - theta));
  }
  // After 3 s: the same bounds as the 3-state filter's error budget (joint_filter_motion_test.cpp).
  EXPECT_LT(std::fabs(static_cast<double>(s.x(1)) - bias), 0.1 * kDeg);
  EXPECT_LT(worst_theta, 0.1 * kDeg);
  // The 4-sigma gate refuses a good sample with p = 6e-5 (0.3 expected in 5000); more means a bad gate.
  EXPECT_LE(s.rejected.accel_gated + s.rejected.accel_norm_out_of_range, 3u);
}

}  // namespace
}  // namespace softjoint::estimation
