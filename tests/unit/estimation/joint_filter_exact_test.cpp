// The 3-state filter's arithmetic, parameter checks and refusal of bad data, on hand-computed numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "softjoint/estimation/joint_filter.hpp"
#include "test_support.hpp"

namespace softjoint::estimation {
namespace {

using synth::NoEigenMalloc;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Small round numbers so the prediction can be done on paper.
JointFilterParams<double> paper_params() {
  JointFilterParams<double> p;
  p.noise.gyro_noise_rad_per_s_per_sqrt_Hz = 0.01;
  p.noise.gyro_bias_walk_rad_per_s_per_sqrt_s = 0.001;
  p.noise.accel_noise_m_per_s2_per_sqrt_Hz = 0.02;
  p.accel_process_noise_rad_per_s2_per_sqrt_Hz = 0.5;
  p.unmodelled_accel_rad_per_s2 = 0.3;
  p.unmodelled_accel_fraction = 0.1;
  p.lever_arm_m = 0.3;
  p.accel_from_theta_per_s2 = -4.0;
  p.accel_from_thetadot_per_s = -2.0;
  p.initial_theta_sigma_rad = 0.1;
  p.initial_thetadot_sigma_rad_per_s = 0.2;
  p.initial_bias_sigma_rad_per_s = 0.05;
  return p;
}

TEST(JointFilterParams, DefaultsAreValidInBothPrecisions) {
  EXPECT_EQ(validate(JointFilterParams<double>{}), FilterParamsStatus::kOk);
  EXPECT_EQ(validate(JointFilterParams<float>{}), FilterParamsStatus::kOk);
  EXPECT_EQ(validate(paper_params()), FilterParamsStatus::kOk);
}

TEST(JointFilterParams, EachBadValueIsNamed) {
  auto check = [](auto mutate, FilterParamsStatus expected) {
    JointFilterParams<double> p = paper_params();
    mutate(p);
    EXPECT_EQ(validate(p), expected) << to_string(expected);
  };
  using P = JointFilterParams<double>;
  check([](P& p) { p.noise.gyro_noise_rad_per_s_per_sqrt_Hz = kNaN; }, FilterParamsStatus::kNonFinite);
  check([](P& p) { p.lever_arm_m = kNaN; }, FilterParamsStatus::kNonFinite);
  check([](P& p) { p.gates.max_step_s = kNaN; }, FilterParamsStatus::kNonFinite);
  check([](P& p) { p.noise.gyro_noise_rad_per_s_per_sqrt_Hz = 0.0; },
        FilterParamsStatus::kNonPositiveGyroNoise);
  check([](P& p) { p.noise.gyro_bias_walk_rad_per_s_per_sqrt_s = -1e-6; },
        FilterParamsStatus::kNegativeBiasWalk);
  check([](P& p) { p.noise.accel_noise_m_per_s2_per_sqrt_Hz = 0.0; },
        FilterParamsStatus::kNonPositiveAccelNoise);
  check([](P& p) { p.accel_process_noise_rad_per_s2_per_sqrt_Hz = -1.0; },
        FilterParamsStatus::kNegativeProcessNoise);
  check([](P& p) { p.unmodelled_accel_fraction = -0.1; }, FilterParamsStatus::kNegativeProcessNoise);
  check([](P& p) { p.lever_arm_m = -0.3; }, FilterParamsStatus::kNegativeLeverArm);
  check([](P& p) { p.gates.gravity_m_per_s2 = 0.0; }, FilterParamsStatus::kNonPositiveGravity);
  check([](P& p) { p.gates.gyro_limit_rad_per_s = 0.0; }, FilterParamsStatus::kNonPositiveGyroLimit);
  check([](P& p) { p.gates.accel_norm_tolerance_m_per_s2 = 0.0; },
        FilterParamsStatus::kNonPositiveAccelTolerance);
  check([](P& p) { p.gates.innovation_gate_chi2 = 0.5; }, FilterParamsStatus::kGateTooSmall);
  check([](P& p) { p.gates.max_step_s = 0.0; }, FilterParamsStatus::kNonPositiveMaxStep);
  check([](P& p) { p.initial_bias_sigma_rad_per_s = 0.0; }, FilterParamsStatus::kNonPositiveInitialSigma);
  // rho = sqrt(4) + 2 = 4 1/s: 0.125 s is exactly the limit, a little more is refused.
  check([](P& p) { p.gates.max_step_s = 0.125; }, FilterParamsStatus::kOk);
  check([](P& p) { p.gates.max_step_s = 0.13; }, FilterParamsStatus::kStepTooLongForModel);
}

TEST(JointFilterParams, ReasonsAreReadable) {
  EXPECT_STREQ(to_string(FilterParamsStatus::kOk), "ok");
  EXPECT_NE(std::strstr(to_string(FilterParamsStatus::kStepTooLongForModel), "max_step_s"), nullptr);
  EXPECT_NE(std::strstr(to_string(FilterParamsStatus::kNegativeLeverArm), "lever arm"), nullptr);
  EXPECT_STRNE(to_string(FilterParamsStatus::kNonPositiveGyroNoise),
               to_string(FilterParamsStatus::kNonPositiveAccelNoise));
}

TEST(JointFilter, ResetUsesInitialSigmas) {
  const auto s = joint_filter_reset(paper_params(), 0.1, 0.5, 0.02);
  EXPECT_DOUBLE_EQ(s.x(kJointTheta), 0.1);
  EXPECT_DOUBLE_EQ(s.x(kJointThetaDot), 0.5);
  EXPECT_DOUBLE_EQ(s.x(kJointBias), 0.02);
  EXPECT_DOUBLE_EQ(s.P(0, 0), 0.01);
  EXPECT_DOUBLE_EQ(s.P(1, 1), 0.04);
  EXPECT_DOUBLE_EQ(s.P(2, 2), 0.0025);
  EXPECT_DOUBLE_EQ(s.P(0, 1), 0.0);
  EXPECT_EQ(s.rejected.bad_step, 0u);
}

// One prediction over dt = 0.01 s with a_theta = -4, a_thetadot = -2, drive = 1, from x = [0.1, 0.5, 0.02]:
//   F2 = I + A h + A^2 h^2/2, A = [[0, 1], [-4, -2]], A^2 = [[-4, -2], [8, 0]]
//      = [[1 - 4 h^2/2, h - 2 h^2/2], [-4 h + 8 h^2/2, 1 - 2 h]] = [[0.9998, 0.0099], [-0.0396, 0.98]]
//   G  = [h^2/2, h - 2 h^2/2] = [0.00005, 0.0099]
//   theta    = 0.9998 * 0.1 + 0.0099 * 0.5 + 0.00005 = 0.10498
//   thetadot = -0.0396 * 0.1 + 0.98 * 0.5 + 0.0099  = 0.49594
//   P = F diag(0.01, 0.04, 0.0025) F' + Q, q = 0.25, Q2 = q [[h^3/3, h^2/2], [h^2/2, h]], Q_bb = 1e-6 h
TEST(JointFilter, PredictMatchesHandComputation) {
  const auto params = paper_params();
  auto s = joint_filter_reset(params, 0.1, 0.5, 0.02);
  {
    NoEigenMalloc guard;
    ASSERT_TRUE(joint_filter_predict(s, params, 1.0, 0.01));
  }
  EXPECT_NEAR(s.x(kJointTheta), 0.10498, 1e-15);
  EXPECT_NEAR(s.x(kJointThetaDot), 0.49594, 1e-15);
  EXPECT_DOUBLE_EQ(s.x(kJointBias), 0.02);
  const double q = 0.25, h = 0.01;
  EXPECT_NEAR(s.P(0, 0), 0.9998 * 0.9998 * 0.01 + 0.0099 * 0.0099 * 0.04 + q * h * h * h / 3.0, 1e-16);
  EXPECT_NEAR(s.P(0, 1), 0.9998 * -0.0396 * 0.01 + 0.0099 * 0.98 * 0.04 + q * h * h / 2.0, 1e-16);
  EXPECT_NEAR(s.P(1, 1), 0.0396 * 0.0396 * 0.01 + 0.98 * 0.98 * 0.04 + q * h, 1e-16);
  EXPECT_NEAR(s.P(2, 2), 0.0025 + 1e-6 * h, 1e-16);
  EXPECT_EQ(s.P(0, 2), 0.0);
  EXPECT_EQ(s.P(1, 0), s.P(0, 1));
}

// Reference EKF update in the textbook form x + K nu, P - K S K' (the filter uses Joseph's form, equal in
// exact arithmetic), on plain arrays.
struct Ref {
  double x[3];
  double P[3][3];
  void update(const double H[3], double nu, double r) {
    double PH[3];
    for (int i = 0; i < 3; ++i) PH[i] = P[i][0] * H[0] + P[i][1] * H[1] + P[i][2] * H[2];
    const double S = H[0] * PH[0] + H[1] * PH[1] + H[2] * PH[2] + r;
    double K[3];
    for (int i = 0; i < 3; ++i) K[i] = PH[i] / S;
    for (int i = 0; i < 3; ++i) x[i] += K[i] * nu;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) P[i][j] -= K[i] * S * K[j];
  }
};

// The accelerometer's angle as physics predicts it for a state (independent of the filter's algebra).
double predicted_accel_angle(const JointFilterParams<double>& p, const double x[3], double drive) {
  const double g = p.gates.gravity_m_per_s2, r = p.lever_arm_m;
  const double accel = p.accel_from_theta_per_s2 * x[0] + p.accel_from_thetadot_per_s * x[1] + drive;
  const double fx = -g * std::sin(x[0]) + r * accel;
  const double fy = g * std::cos(x[0]) - r * x[1] * x[1];
  return std::atan2(-fx, fy);
}

TEST(JointFilter, FullStepMatchesReferenceEkf) {
  const auto params = paper_params();
  const double dt = 0.01, drive = 1.0;
  auto s = joint_filter_reset(params, 0.1, 0.5, 0.02);
  auto predicted = s;
  ASSERT_TRUE(joint_filter_predict(predicted, params, drive, dt));

  JointFilterInput<double> in;
  in.drive_rad_per_s2 = drive;
  in.imu.gyro_z_rad_per_s = 0.56f;
  in.imu.accel_x_m_per_s2 = -0.95f;
  in.imu.accel_y_m_per_s2 = 9.70f;
  JointFilterOutput<double> out{};
  {
    NoEigenMalloc guard;
    out = joint_filter_step(s, params, in, dt);
  }
  EXPECT_EQ(out.flags, kGyroUsed | kAccelUsed);

  Ref ref;
  for (int i = 0; i < 3; ++i) {
    ref.x[i] = predicted.x(i);
    for (int j = 0; j < 3; ++j) ref.P[i][j] = predicted.P(i, j);
  }
  // Gyro: z = thetadot + bias, variance N^2 / dt.
  const double h_gyro[3] = {0.0, 1.0, 1.0};
  ref.update(h_gyro, static_cast<double>(0.56f) - ref.x[1] - ref.x[2], 0.01 * 0.01 / dt);
  // Accelerometer: Jacobian by central differences of the physical prediction.
  double h_acc[3];
  for (int i = 0; i < 3; ++i) {
    double xp[3] = {ref.x[0], ref.x[1], ref.x[2]}, xm[3] = {ref.x[0], ref.x[1], ref.x[2]};
    xp[i] += 1e-6;
    xm[i] -= 1e-6;
    h_acc[i] = (predicted_accel_angle(params, xp, drive) - predicted_accel_angle(params, xm, drive)) / 2e-6;
  }
  const double g = params.gates.gravity_m_per_s2, r = 0.3;
  const double accel = -4.0 * ref.x[0] - 2.0 * ref.x[1] + drive;
  const double fx = -g * std::sin(ref.x[0]) + r * accel,
               fy = g * std::cos(ref.x[0]) - r * ref.x[1] * ref.x[1];
  const double f2 = fx * fx + fy * fy;
  const double terms = std::fabs(-4.0 * ref.x[0] + drive) + std::fabs(-2.0 * ref.x[1]);
  const double sigma_e2 = 0.3 * 0.3 + 0.1 * terms * 0.1 * terms;
  const double r_acc = 0.02 * 0.02 / dt / f2 + (r * fy / f2) * (r * fy / f2) * sigma_e2;
  ref.update(h_acc,
             std::atan2(static_cast<double>(0.95f), static_cast<double>(9.70f)) -
                 predicted_accel_angle(params, ref.x, drive),
             r_acc);

  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(s.x(i), ref.x[i], 1e-9) << i;
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(s.P(i, j), ref.P[i][j], 1e-12 + 1e-7 * std::fabs(ref.P[i][j])) << i << j;
  }
  EXPECT_DOUBLE_EQ(out.theta_rad, s.x(kJointTheta));
  EXPECT_DOUBLE_EQ(out.thetadot_rad_per_s, s.x(kJointThetaDot));
  EXPECT_DOUBLE_EQ(out.gyro_bias_rad_per_s, s.x(kJointBias));
  EXPECT_DOUBLE_EQ(out.theta_sigma_rad, std::sqrt(s.P(0, 0)));
  // Both measurements pulled the estimate: the gyro said faster, the accelerometer said a larger angle.
  EXPECT_GT(s.x(kJointThetaDot) + s.x(kJointBias), predicted.x(kJointThetaDot) + predicted.x(kJointBias));
}

// A step whose sample is refused leaves exactly the prediction.
void expect_equal_states(const JointFilterState<double>& a, const JointFilterState<double>& b) {
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a.x(i), b.x(i)) << i;
    for (int j = 0; j < 3; ++j) EXPECT_EQ(a.P(i, j), b.P(i, j)) << i << j;
  }
}

JointFilterInput<double> at_rest(double theta) {
  JointFilterInput<double> in;
  in.imu.gyro_z_rad_per_s = 0.0f;
  in.imu.accel_x_m_per_s2 = static_cast<float>(-9.80665 * std::sin(theta));
  in.imu.accel_y_m_per_s2 = static_cast<float>(9.80665 * std::cos(theta));
  return in;
}

// A filter that has settled at rest at 0.2 rad (small covariance), so that gates are tight.
JointFilterState<double> settled(const JointFilterParams<double>& params) {
  auto s = joint_filter_reset(params, 0.2);
  for (int k = 0; k < 2000; ++k) joint_filter_step(s, params, at_rest(0.2), 0.001);
  EXPECT_EQ(s.rejected.accel_gated + s.rejected.gyro_gated, 0u);
  return s;
}

TEST(JointFilterRejection, NonFiniteSamplesAreCountedAndLeaveThePrediction) {
  const JointFilterParams<double> params;
  const auto s0 = settled(params);
  auto expected = s0;
  ASSERT_TRUE(joint_filter_predict(expected, params, 0.0, 0.001));

  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  auto s = s0;
  JointFilterInput<double> bad = at_rest(0.2);
  bad.imu.gyro_z_rad_per_s = nan;
  bad.imu.accel_x_m_per_s2 = inf;
  const auto out = joint_filter_step(s, params, bad, 0.001);
  expect_equal_states(s, expected);
  EXPECT_EQ(out.flags, kGyroNonFinite | kAccelNonFinite);
  EXPECT_EQ(s.rejected.gyro_non_finite, 1u);
  EXPECT_EQ(s.rejected.accel_non_finite, 1u);

  // NaN in only one accelerometer axis still refuses the accelerometer but uses the gyro.
  auto s2 = s0;
  JointFilterInput<double> half = at_rest(0.2);
  half.imu.accel_y_m_per_s2 = nan;
  EXPECT_EQ(joint_filter_step(s2, params, half, 0.001).flags, kGyroUsed | kAccelNonFinite);
  EXPECT_TRUE(s2.x.allFinite());
}

TEST(JointFilterRejection, ImplausibleSamplesAreCountedAndLeaveThePrediction) {
  const JointFilterParams<double> params;
  const auto s0 = settled(params);
  auto expected = s0;
  ASSERT_TRUE(joint_filter_predict(expected, params, 0.0, 0.001));

  // Gyro beyond its plausibility limit, specific force of 3 g.
  auto s = s0;
  JointFilterInput<double> spike = at_rest(0.2);
  spike.imu.gyro_z_rad_per_s = 25.0f;
  spike.imu.accel_x_m_per_s2 *= 3.0f;
  spike.imu.accel_y_m_per_s2 *= 3.0f;
  EXPECT_EQ(joint_filter_step(s, params, spike, 0.001).flags, kGyroOutOfRange | kAccelNormOutOfRange);
  expect_equal_states(s, expected);
  EXPECT_EQ(s.rejected.gyro_out_of_range, 1u);
  EXPECT_EQ(s.rejected.accel_norm_out_of_range, 1u);

  // Plausible in range but far outside the innovation gate: a 2 rad/s gyro jump and a 20 deg angle jump at
  // |f| = g.
  auto s2 = s0;
  JointFilterInput<double> jump = at_rest(0.2 + 20.0 * synth::kDeg);
  jump.imu.gyro_z_rad_per_s = 2.0f;
  EXPECT_EQ(joint_filter_step(s2, params, jump, 0.001).flags, kGyroGated | kAccelGated);
  expect_equal_states(s2, expected);
  EXPECT_EQ(s2.rejected.gyro_gated, 1u);
  EXPECT_EQ(s2.rejected.accel_gated, 1u);
}

TEST(JointFilterRejection, BadStepChangesNothing) {
  const JointFilterParams<double> params;
  const auto s0 = settled(params);
  const double bad_steps[] = {0.0, -0.001, kNaN, std::numeric_limits<double>::infinity(), 0.021};
  auto s = s0;
  for (double dt : bad_steps) {
    EXPECT_EQ(joint_filter_step(s, params, at_rest(0.2), dt).flags, kStepSkipped) << dt;
    EXPECT_FALSE(joint_filter_predict(s, params, 0.0, dt)) << dt;
  }
  JointFilterInput<double> bad_drive = at_rest(0.2);
  bad_drive.drive_rad_per_s2 = kNaN;
  EXPECT_EQ(joint_filter_step(s, params, bad_drive, 0.001).flags, kStepSkipped);
  EXPECT_FALSE(joint_filter_predict(s, params, kNaN, 0.001));
  auto expected = s0;
  expected.rejected.bad_step = 12;
  expect_equal_states(s, expected);
  EXPECT_EQ(s.rejected.bad_step, 12u);
}

TEST(JointFilterRejection, BrokenCovarianceIsRepairedNotPropagated) {
  const auto params = paper_params();
  auto s = joint_filter_reset(params, 0.1);
  s.P(0, 0) = -1.0;  // e.g. memory corruption
  const auto out = joint_filter_step(s, params, at_rest(0.1), 0.001);
  EXPECT_TRUE(out.flags & kCovarianceRepaired);
  EXPECT_EQ(s.rejected.covariance_repairs, 1u);
  const auto fresh = joint_filter_reset(params, 0.1);
  expect_equal_states(s, fresh);

  auto s2 = joint_filter_reset(params, 0.1);
  s2.x(1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(joint_filter_predict(s2, params, 0.0, 0.001));
  EXPECT_TRUE(s2.x.allFinite());
  EXPECT_EQ(s2.rejected.covariance_repairs, 1u);
}

TEST(JointFilter, FloatMatchesDoubleOnOneStep) {
  const auto pd = paper_params();
  JointFilterParams<float> pf;
  pf.noise.gyro_noise_rad_per_s_per_sqrt_Hz = 0.01f;
  pf.noise.gyro_bias_walk_rad_per_s_per_sqrt_s = 0.001f;
  pf.noise.accel_noise_m_per_s2_per_sqrt_Hz = 0.02f;
  pf.accel_process_noise_rad_per_s2_per_sqrt_Hz = 0.5f;
  pf.unmodelled_accel_rad_per_s2 = 0.3f;
  pf.unmodelled_accel_fraction = 0.1f;
  pf.accel_from_theta_per_s2 = -4.0f;
  pf.accel_from_thetadot_per_s = -2.0f;
  pf.initial_theta_sigma_rad = 0.1f;
  pf.initial_thetadot_sigma_rad_per_s = 0.2f;
  pf.initial_bias_sigma_rad_per_s = 0.05f;
  ASSERT_EQ(validate(pf), FilterParamsStatus::kOk);
  auto sd = joint_filter_reset(pd, 0.1, 0.5, 0.02);
  auto sf = joint_filter_reset(pf, 0.1f, 0.5f, 0.02f);
  JointFilterInput<double> in;
  in.drive_rad_per_s2 = 1.0;
  in.imu = {0.56f, -0.95f, 9.70f};
  JointFilterInput<float> inf;
  inf.drive_rad_per_s2 = 1.0f;
  inf.imu = in.imu;
  const auto od = joint_filter_step(sd, pd, in, 0.01);
  const auto of = joint_filter_step(sf, pf, inf, 0.01f);
  EXPECT_EQ(od.flags, of.flags);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(static_cast<double>(sf.x(i)), sd.x(i), 1e-6) << i;
  EXPECT_NEAR(static_cast<double>(sf.P(0, 0)), sd.P(0, 0), 1e-6 * sd.P(0, 0) * 10.0);
}

}  // namespace
}  // namespace softjoint::estimation
