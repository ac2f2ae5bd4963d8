// The disturbance state d of offset-free control (joint_filter.hpp): a constant error of the model's
// equilibrium angle, with the joint at rest, is learned as d and no longer pulls the angle estimate.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "softjoint/estimation/joint_filter.hpp"
#include "test_support.hpp"

namespace softjoint::estimation {
namespace {

using namespace synth;

constexpr double kDt = 0.001;
constexpr double kG = 9.80665;
// The equilibrium-plane model of the tuned controller (sim_host/params/controller_tuned.ini): K_s/I, K_d/I.
constexpr double kKsOverI = 33.6432407 / 0.074453344;  // 452 1/s^2
constexpr double kKdOverI = 2.80537399 / 0.074453344;  // 37.7 1/s
constexpr double kModelEquilibriumRad = 10.0 * kDeg;   // what the model's plane says for the held pressures
constexpr double kPlaneErrorRad = 3.0 * kDeg;          // what it gets wrong: the joint rests 3 deg further

JointFilterParams<float> plane_params(bool with_disturbance) {
  JointFilterParams<float> p;
  p.accel_from_theta_per_s2 = static_cast<float>(-kKsOverI);
  p.accel_from_thetadot_per_s = static_cast<float>(-kKdOverI);
  p.accel_from_disturbance_per_s2 = with_disturbance ? static_cast<float>(kKsOverI) : 0.0f;
  p.disturbance_walk_rad_per_sqrt_s = 1.0f;  // the tuned value
  p.initial_bias_sigma_rad_per_s = 0.02f;
  p.gates.max_step_s = 0.005f;
  // The filter starts at the accelerometer's angle, so its prior on theta is the accelerometer's accuracy. With
  // the default 0.5 rad against d's 0.1 rad the first samples book the plane's error mostly as an angle error
  // (measured: the estimate leaves the truth by 3.6 deg within 50 ms and is still 0.17 deg off after 3 s, d at
  // 2.83 of 3 deg), because at rest the accelerometer sees theta and d almost only through the model's
  // predicted link acceleration r K_s/I (d - theta + ...), 14 times more than through gravity.
  p.initial_theta_sigma_rad = 0.01f;
  return p;
}

struct RestRun {
  double theta_error_max_rad = 0.0;      // |estimate - truth| over the whole run after the first 0.1 s
  double theta_error_end_rad = 0.0;      // mean over the last 0.5 s
  double disturbance_end_rad = 0.0;      // mean over the last 0.5 s
  double disturbance_abs_max_rad = 0.0;  // over the whole run
  std::uint32_t gated = 0;
};

// The joint rests at the model's angle plus the plane's error; the IMU has PLANT.md's worst-case white noise
// (no bias), the filter starts where the first accelerometer sample says with d = 0.
RestRun run_at_rest(const JointFilterParams<float>& p, double seconds) {
  const double theta = kModelEquilibriumRad + kPlaneErrorRad;
  const float drive = static_cast<float>(kKsOverI * kModelEquilibriumRad);  // K_s/I (alpha_1 + alpha_2 P_0 + ...)
  const double gyro_sigma = static_cast<double>(p.noise.gyro_noise_rad_per_s_per_sqrt_Hz) / std::sqrt(kDt);
  const double accel_sigma = static_cast<double>(p.noise.accel_noise_m_per_s2_per_sqrt_Hz) / std::sqrt(kDt);
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto sample = [&] {
    JointFilterInput<float> in;
    in.drive_rad_per_s2 = drive;
    in.imu.gyro_z_rad_per_s = static_cast<float>(gyro_sigma * normal(rng));
    in.imu.accel_x_m_per_s2 = static_cast<float>(-kG * std::sin(theta) + accel_sigma * normal(rng));
    in.imu.accel_y_m_per_s2 = static_cast<float>(kG * std::cos(theta) + accel_sigma * normal(rng));
    return in;
  };
  const JointFilterInput<float> first = sample();
  auto s = joint_filter_reset(p, accel_angle_rad(first.imu.accel_x_m_per_s2, first.imu.accel_y_m_per_s2));
  RestRun r;
  const int steps = static_cast<int>(seconds / kDt);
  const int tail = static_cast<int>(0.5 / kDt);
  for (int k = 0; k < steps; ++k) {
    const JointFilterOutput<float> out = joint_filter_step(s, p, sample(), static_cast<float>(kDt));
    const double e = static_cast<double>(out.theta_rad) - theta;
    const double d = static_cast<double>(out.disturbance_rad);
    if (k >= 100) r.theta_error_max_rad = std::fmax(r.theta_error_max_rad, std::fabs(e));
    r.disturbance_abs_max_rad = std::fmax(r.disturbance_abs_max_rad, std::fabs(d));
    if (k >= steps - tail) {
      r.theta_error_end_rad += e / tail;
      r.disturbance_end_rad += d / tail;
    }
  }
  r.gated = s.rejected.accel_gated + s.rejected.gyro_gated;
  return r;
}

TEST(JointFilterDisturbance, ConstantPlaneErrorAtRestIsLearnedAsD) {
  const JointFilterParams<float> p = plane_params(true);
  ASSERT_EQ(validate(p), FilterParamsStatus::kOk);
  const RestRun r = run_at_rest(p, 3.0);
  // d converges to the plane's error ...
  EXPECT_NEAR(r.disturbance_end_rad, kPlaneErrorRad, 0.05 * kDeg) << r.disturbance_end_rad / kDeg << " deg";
  // ... and the angle estimate stays on the truth throughout, the learning of d included.
  // With the accelerometer read as a vector the start (d unknown, the bias at its prior) costs more: 0.55 deg
  // at the worst after 0.1 s and one gated sample (0.1 deg and none with the angle).
  EXPECT_LT(r.theta_error_max_rad, 0.6 * kDeg) << r.theta_error_max_rad / kDeg << " deg";
  EXPECT_LT(std::fabs(r.theta_error_end_rad), 0.02 * kDeg) << r.theta_error_end_rad / kDeg << " deg";
  EXPECT_LE(r.gated, 1u);
}

TEST(JointFilterDisturbance, WithoutTheDisturbanceModelDStaysExactlyZero) {
  const JointFilterParams<float> p = plane_params(false);
  ASSERT_EQ(validate(p), FilterParamsStatus::kOk);
  const RestRun r = run_at_rest(p, 3.0);
  EXPECT_EQ(r.disturbance_abs_max_rad, 0.0);
}

}  // namespace
}  // namespace softjoint::estimation
