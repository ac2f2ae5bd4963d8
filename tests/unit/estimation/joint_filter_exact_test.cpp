// The joint filter's arithmetic, parameter checks and refusal of bad data, on hand-computed numbers.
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
  // The disturbance d enters where theta does with the opposite sign (the equilibrium plane's a_d = -a_theta);
  // a_u's walk is chosen so its stationary variance is round: 20^2 * 0.05 / 2 = 10 (rad/s^2)^2.
  p.accel_from_disturbance_per_s2 = 4.0;
  p.initial_disturbance_sigma_rad = 0.1;
  p.disturbance_walk_rad_per_sqrt_s = 0.02;
  p.unmodelled_accel_walk_rad_per_s2_per_sqrt_s = 20.0;
  p.unmodelled_accel_time_constant_s = 0.05;
  p.initial_accel_bias_sigma_m_per_s2 = 0.2;
  p.accel_bias_walk_m_per_s2_per_sqrt_s = 1e-4;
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
  check([](P& p) { p.centripetal_error_fraction = -1.0; }, FilterParamsStatus::kNegativeProcessNoise);
  check([](P& p) { p.centripetal_error_fraction = kNaN; }, FilterParamsStatus::kNonFinite);
  check([](P& p) { p.accel_bias_learning_max_rate_rad_per_s = -0.1; }, FilterParamsStatus::kNegativeProcessNoise);
  check([](P& p) { p.lever_arm_m = -0.3; }, FilterParamsStatus::kNegativeLeverArm);
  check([](P& p) { p.gates.gravity_m_per_s2 = 0.0; }, FilterParamsStatus::kNonPositiveGravity);
  check([](P& p) { p.gates.gyro_limit_rad_per_s = 0.0; }, FilterParamsStatus::kNonPositiveGyroLimit);
  check([](P& p) { p.gates.accel_norm_tolerance_m_per_s2 = 0.0; },
        FilterParamsStatus::kNonPositiveAccelTolerance);
  check([](P& p) { p.gates.innovation_gate_chi2 = 0.5; }, FilterParamsStatus::kGateTooSmall);
  check([](P& p) { p.gates.max_step_s = 0.0; }, FilterParamsStatus::kNonPositiveMaxStep);
  check([](P& p) { p.initial_bias_sigma_rad_per_s = 0.0; }, FilterParamsStatus::kNonPositiveInitialSigma);
  check([](P& p) { p.initial_disturbance_sigma_rad = 0.0; }, FilterParamsStatus::kNonPositiveInitialSigma);
  check([](P& p) { p.initial_accel_bias_sigma_m_per_s2 = 0.0; }, FilterParamsStatus::kNonPositiveInitialSigma);
  check([](P& p) { p.accel_from_disturbance_per_s2 = kNaN; }, FilterParamsStatus::kNonFinite);
  check([](P& p) { p.unmodelled_accel_time_constant_s = kNaN; }, FilterParamsStatus::kNonFinite);
  check([](P& p) { p.disturbance_walk_rad_per_sqrt_s = -1e-3; }, FilterParamsStatus::kNegativeProcessNoise);
  check([](P& p) { p.unmodelled_accel_walk_rad_per_s2_per_sqrt_s = -1.0; },
        FilterParamsStatus::kNegativeProcessNoise);
  check([](P& p) { p.accel_bias_walk_m_per_s2_per_sqrt_s = -1e-6; }, FilterParamsStatus::kNegativeProcessNoise);
  // rho = sqrt(4) + 2 = 4 1/s: 0.125 s is exactly the limit, a little more is refused (a_u's time constant is
  // raised to 2 * 0.125 s so that it does not refuse first).
  check(
      [](P& p) {
        p.gates.max_step_s = 0.125;
        p.unmodelled_accel_time_constant_s = 0.25;
      },
      FilterParamsStatus::kOk);
  check(
      [](P& p) {
        p.gates.max_step_s = 0.13;
        p.unmodelled_accel_time_constant_s = 0.26;
      },
      FilterParamsStatus::kStepTooLongForModel);
  // a_u decays by 1 - dt / tau_u per step: tau_u below twice the longest step is refused.
  check([](P& p) { p.unmodelled_accel_time_constant_s = 2.0 * p.gates.max_step_s; }, FilterParamsStatus::kOk);
  check([](P& p) { p.unmodelled_accel_time_constant_s = 1.9 * p.gates.max_step_s; },
        FilterParamsStatus::kStepTooLongForModel);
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
  EXPECT_EQ(s.x(kJointDisturbance), 0.0);
  EXPECT_EQ(s.x(kJointUnmodelledAccel), 0.0);
  EXPECT_EQ(s.x(kJointAccelBiasX), 0.0);
  EXPECT_EQ(s.x(kJointAccelBiasY), 0.0);
  EXPECT_DOUBLE_EQ(s.P(kJointDisturbance, kJointDisturbance), 0.01);
  EXPECT_DOUBLE_EQ(s.P(kJointUnmodelledAccel, kJointUnmodelledAccel), 10.0);  // stationary: q_u^2 tau_u / 2
  EXPECT_DOUBLE_EQ(s.P(kJointAccelBiasX, kJointAccelBiasX), 0.04);
  EXPECT_DOUBLE_EQ(s.P(kJointAccelBiasY, kJointAccelBiasY), 0.04);
  // Diagonal: every off-diagonal entry is zero.
  for (int i = 0; i < kJointStates; ++i) {
    for (int j = 0; j < kJointStates; ++j) {
      if (i != j) {
        EXPECT_EQ(s.P(i, j), 0.0) << i << j;
      }
    }
  }
  EXPECT_EQ(s.rejected.bad_step, 0u);
}

TEST(JointFilter, WithoutADisturbanceModelDIsAKnownZero) {
  JointFilterParams<double> p = paper_params();
  p.accel_from_disturbance_per_s2 = 0.0;
  const auto s = joint_filter_reset(p, 0.1);
  // Not the prior 0.1^2: a tiny variance that only keeps P definite for the health check.
  EXPECT_DOUBLE_EQ(s.P(kJointDisturbance, kJointDisturbance), 1e-12);
}

// One prediction over dt = 0.01 s with a_theta = -4, a_thetadot = -2, drive = 1, from x = [0.1, 0.5, 0.02]:
//   F2 = I + A h + A^2 h^2/2, A = [[0, 1], [-4, -2]], A^2 = [[-4, -2], [8, 0]]
//      = [[1 - 4 h^2/2, h - 2 h^2/2], [-4 h + 8 h^2/2, 1 - 2 h]] = [[0.9998, 0.0099], [-0.0396, 0.98]]
//   G  = [h^2/2, h - 2 h^2/2] = [0.00005, 0.0099]
//   theta    = 0.9998 * 0.1 + 0.0099 * 0.5 + 0.00005 = 0.10498
//   thetadot = -0.0396 * 0.1 + 0.98 * 0.5 + 0.0099  = 0.49594
//   P = F diag(0.01, 0.04, 0.0025, 0.01, 10, 0.04, 0.04) F' + Q, q = 0.25, Q2 = q [[h^3/3, h^2/2], [h^2/2, h]],
//   Q_bb = 1e-6 h, Q_dd = 0.02^2 h, Q_uu = 20^2 h, Q_ff = 1e-8 h; the columns of d and a_u in F are a_d G and G,
//   a_u decays by 1 - h / 0.05 = 0.8.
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
  const double g0 = 0.00005, g1 = 0.0099, ad = 4.0, pdd = 0.01, puu = 10.0;
  EXPECT_NEAR(s.P(0, 0),
              0.9998 * 0.9998 * 0.01 + 0.0099 * 0.0099 * 0.04 + ad * g0 * ad * g0 * pdd + g0 * g0 * puu +
                  q * h * h * h / 3.0,
              1e-16);
  EXPECT_NEAR(s.P(0, 1),
              0.9998 * -0.0396 * 0.01 + 0.0099 * 0.98 * 0.04 + ad * g0 * ad * g1 * pdd + g0 * g1 * puu +
                  q * h * h / 2.0,
              1e-16);
  EXPECT_NEAR(s.P(1, 1),
              0.0396 * 0.0396 * 0.01 + 0.98 * 0.98 * 0.04 + ad * g1 * ad * g1 * pdd + g1 * g1 * puu + q * h, 1e-15);
  EXPECT_NEAR(s.P(2, 2), 0.0025 + 1e-6 * h, 1e-16);
  EXPECT_EQ(s.P(0, 2), 0.0);
  EXPECT_EQ(s.P(1, 0), s.P(0, 1));
  // d is a random walk that the angle and rate now depend on; a_u decays and is walked.
  EXPECT_NEAR(s.P(kJointDisturbance, kJointDisturbance), pdd + 0.02 * 0.02 * h, 1e-16);
  EXPECT_NEAR(s.P(kJointTheta, kJointDisturbance), ad * g0 * pdd, 1e-16);
  EXPECT_NEAR(s.P(kJointThetaDot, kJointDisturbance), ad * g1 * pdd, 1e-16);
  EXPECT_NEAR(s.P(kJointUnmodelledAccel, kJointUnmodelledAccel), 0.8 * 0.8 * puu + 400.0 * h, 1e-13);
  EXPECT_NEAR(s.P(kJointThetaDot, kJointUnmodelledAccel), g1 * 0.8 * puu, 1e-15);
  EXPECT_EQ(s.P(kJointDisturbance, kJointUnmodelledAccel), 0.0);
  EXPECT_NEAR(s.P(kJointAccelBiasX, kJointAccelBiasX), 0.04 + 1e-8 * h, 1e-16);
  EXPECT_EQ(s.P(kJointTheta, kJointAccelBiasX), 0.0);
}

// The disturbances act like the drive: from d = 0.05 rad and a_u = 0.3 rad/s^2 the forcing is
// 1 + 4 * 0.05 + 0.3 = 1.5 rad/s^2:
//   theta    = 0.9998 * 0.1 + 0.0099 * 0.5 + 0.00005 * 1.5 = 0.105005
//   thetadot = -0.0396 * 0.1 + 0.98 * 0.5 + 0.0099 * 1.5  = 0.50089
//   a_u      = 0.3 * 0.8 = 0.24, d unchanged.
TEST(JointFilter, DisturbancesEnterThePredictionLikeTheDrive) {
  const auto params = paper_params();
  auto s = joint_filter_reset(params, 0.1, 0.5, 0.02);
  s.x(kJointDisturbance) = 0.05;
  s.x(kJointUnmodelledAccel) = 0.3;
  ASSERT_TRUE(joint_filter_predict(s, params, 1.0, 0.01));
  EXPECT_NEAR(s.x(kJointTheta), 0.105005, 1e-15);
  EXPECT_NEAR(s.x(kJointThetaDot), 0.50089, 1e-15);
  EXPECT_NEAR(s.x(kJointUnmodelledAccel), 0.24, 1e-15);
  EXPECT_EQ(s.x(kJointDisturbance), 0.05);
  EXPECT_EQ(s.x(kJointBias), 0.02);
}

// Reference EKF update in the textbook form x + K nu, P - K S K' (the filter uses Joseph's form, equal in
// exact arithmetic), on plain arrays.
constexpr int N = kJointStates;
struct Ref {
  double x[N];
  double P[N][N];
  void update(const double H[N], double nu, double r) {
    double PH[N];
    double S = r;
    for (int i = 0; i < N; ++i) {
      PH[i] = 0.0;
      for (int j = 0; j < N; ++j) PH[i] += P[i][j] * H[j];
      S += H[i] * PH[i];
    }
    double K[N];
    for (int i = 0; i < N; ++i) K[i] = PH[i] / S;
    for (int i = 0; i < N; ++i) x[i] += K[i] * nu;
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) P[i][j] -= K[i] * S * K[j];
  }
  // The same with the gains of `frozen` states held at zero: the optimal gain of the others, and Joseph's form
  // written out as the two matrix products, (I - K H) P (I - K H)' + K r K'.
  void update_frozen(const double H[N], double nu, double r, const bool frozen[N]) {
    double PH[N];
    double S = r;
    for (int i = 0; i < N; ++i) {
      PH[i] = 0.0;
      for (int j = 0; j < N; ++j) PH[i] += P[i][j] * H[j];
      S += H[i] * PH[i];
    }
    double K[N], A[N][N], AP[N][N];
    for (int i = 0; i < N; ++i) K[i] = frozen[i] ? 0.0 : PH[i] / S;
    for (int i = 0; i < N; ++i) x[i] += K[i] * nu;
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) A[i][j] = (i == j ? 1.0 : 0.0) - K[i] * H[j];
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) {
        AP[i][j] = 0.0;
        for (int k = 0; k < N; ++k) AP[i][j] += A[i][k] * P[k][j];
      }
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) {
        double v = K[i] * r * K[j];
        for (int k = 0; k < N; ++k) v += AP[i][k] * A[j][k];
        P[i][j] = v;
      }
  }
};

// The model's link acceleration at a state: the A row, the disturbance d, the unmodelled a_u and the drive.
double model_accel(const JointFilterParams<double>& p, const double x[N], double drive) {
  return p.accel_from_theta_per_s2 * x[kJointTheta] + p.accel_from_thetadot_per_s * x[kJointThetaDot] +
         p.accel_from_disturbance_per_s2 * x[kJointDisturbance] + x[kJointUnmodelledAccel] + drive;
}

// The accelerometer's reading as physics predicts it for a state (independent of the filter's algebra): gravity,
// the link's tangential and centripetal acceleration at the lever arm, and the sensor's own bias. axis 0: f_x.
double predicted_accel(const JointFilterParams<double>& p, const double x[N], double drive, int axis) {
  const double g = p.gates.gravity_m_per_s2, r = p.lever_arm_m;
  if (axis == 0) return -g * std::sin(x[kJointTheta]) + r * model_accel(p, x, drive) + x[kJointAccelBiasX];
  return g * std::cos(x[kJointTheta]) - r * x[kJointThetaDot] * x[kJointThetaDot] + x[kJointAccelBiasY];
}

TEST(JointFilter, FullStepMatchesReferenceEkf) {
  const auto params = paper_params();
  const double dt = 0.01, drive = 1.0;
  auto s = joint_filter_reset(params, 0.1, 0.5, 0.02);
  // Every state away from zero, so that each column of the accelerometer's Jacobian is exercised.
  s.x(kJointDisturbance) = 0.03;
  s.x(kJointUnmodelledAccel) = -0.4;
  s.x(kJointAccelBiasX) = 0.05;
  s.x(kJointAccelBiasY) = -0.08;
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
  for (int i = 0; i < N; ++i) {
    ref.x[i] = predicted.x(i);
    for (int j = 0; j < N; ++j) ref.P[i][j] = predicted.P(i, j);
  }
  // Gyro: z = thetadot + bias, variance N^2 / dt.
  double h_gyro[N] = {};
  h_gyro[kJointThetaDot] = 1.0;
  h_gyro[kJointBias] = 1.0;
  ref.update(h_gyro, static_cast<double>(0.56f) - ref.x[kJointThetaDot] - ref.x[kJointBias], 0.01 * 0.01 / dt);
  // Accelerometer: one update per axis, the tangential first; Jacobians by central differences of the
  // physical prediction at the state each update starts from.
  const double r = 0.3;
  const double accel = model_accel(params, ref.x, drive);
  // The fraction scales the model's terms: everything but the damping term, and the damping term.
  const double terms = std::fabs(accel + 2.0 * ref.x[1]) + std::fabs(-2.0 * ref.x[1]);
  const double sigma_e2 = 0.3 * 0.3 + 0.1 * terms * 0.1 * terms;
  const double noise2 = 0.02 * 0.02 / dt;
  const double reading[2] = {static_cast<double>(-0.95f), static_cast<double>(9.70f)};
  for (int axis = 0; axis < 2; ++axis) {
    double h_acc[N];
    for (int i = 0; i < N; ++i) {
      double xp[N], xm[N];
      for (int j = 0; j < N; ++j) xp[j] = xm[j] = ref.x[j];
      xp[i] += 1e-6;
      xm[i] -= 1e-6;
      h_acc[i] = (predicted_accel(params, xp, drive, axis) - predicted_accel(params, xm, drive, axis)) / 2e-6;
    }
    // Tangential: r^2 times the unmodelled acceleration; radial: the centripetal term's own error (fraction 1).
    const double centripetal = params.centripetal_error_fraction * r * ref.x[1] * ref.x[1];
    const double var = axis == 0 ? noise2 + r * r * sigma_e2 : noise2 + centripetal * centripetal;
    // At 0.5 rad/s the joint turns faster than accel_bias_learning_max_rate: the bias's gains are zero.
    bool frozen[N] = {};
    frozen[kJointAccelBiasX] = frozen[kJointAccelBiasY] =
        std::fabs(ref.x[kJointThetaDot]) > params.accel_bias_learning_max_rate_rad_per_s;
    ref.update_frozen(h_acc, reading[axis] - predicted_accel(params, ref.x, drive, axis), var, frozen);
  }

  for (int i = 0; i < N; ++i) {
    EXPECT_NEAR(s.x(i), ref.x[i], 1e-9) << i;
    for (int j = 0; j < N; ++j)
      EXPECT_NEAR(s.P(i, j), ref.P[i][j], 1e-12 + 1e-7 * std::fabs(ref.P[i][j])) << i << j;
  }
  EXPECT_DOUBLE_EQ(out.disturbance_rad, s.x(kJointDisturbance));
  EXPECT_DOUBLE_EQ(out.unmodelled_accel_rad_per_s2, s.x(kJointUnmodelledAccel));
  EXPECT_DOUBLE_EQ(out.accel_bias_x_m_per_s2, s.x(kJointAccelBiasX));
  EXPECT_DOUBLE_EQ(out.accel_bias_y_m_per_s2, s.x(kJointAccelBiasY));
  EXPECT_DOUBLE_EQ(out.theta_rad, s.x(kJointTheta));
  EXPECT_DOUBLE_EQ(out.thetadot_rad_per_s, s.x(kJointThetaDot));
  EXPECT_DOUBLE_EQ(out.gyro_bias_rad_per_s, s.x(kJointBias));
  EXPECT_DOUBLE_EQ(out.theta_sigma_rad, std::sqrt(s.P(0, 0)));
  // Turning at 0.5 rad/s: the accelerometer's bias is not learned.
  EXPECT_EQ(s.x(kJointAccelBiasX), predicted.x(kJointAccelBiasX));
  EXPECT_EQ(s.x(kJointAccelBiasY), predicted.x(kJointAccelBiasY));
  // Both measurements pulled the estimate: the gyro said faster, the accelerometer said a larger angle.
  EXPECT_GT(s.x(kJointThetaDot) + s.x(kJointBias), predicted.x(kJointThetaDot) + predicted.x(kJointBias));
}

// A step whose sample is refused leaves exactly the prediction.
void expect_equal_states(const JointFilterState<double>& a, const JointFilterState<double>& b) {
  for (int i = 0; i < kJointStates; ++i) {
    EXPECT_EQ(a.x(i), b.x(i)) << i;
    for (int j = 0; j < kJointStates; ++j) EXPECT_EQ(a.P(i, j), b.P(i, j)) << i << j;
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
  // |f| = g. The unmodelled acceleration a_u widens the accelerometer's gate by its variance (r / g)^2 P_uu:
  // with the default walk (300 rad/s^2/sqrt(s)) a jump of 40 deg still passes (measured; 80 deg is refused),
  // so the gate is checked on a filter with a small walk, where 10 deg is already refused.
  JointFilterParams<double> tight = params;
  tight.unmodelled_accel_walk_rad_per_s2_per_sqrt_s = 1.0;
  const auto t0 = settled(tight);
  auto expected_tight = t0;
  ASSERT_TRUE(joint_filter_predict(expected_tight, tight, 0.0, 0.001));
  auto s2 = t0;
  JointFilterInput<double> jump = at_rest(0.2 + 20.0 * synth::kDeg);
  jump.imu.gyro_z_rad_per_s = 2.0f;
  EXPECT_EQ(joint_filter_step(s2, tight, jump, 0.001).flags, kGyroGated | kAccelGated);
  expect_equal_states(s2, expected_tight);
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

// A non-finite covariance entry (both triangles, as the filter stores P, or on the diagonal) is repaired: the
// health check reads the lower triangle and the diagonal by the Cholesky factorization and the strict upper one
// by 0 * P(i, j). P(6, 6) = +inf stays alone through the prediction (the dense rows do not read it): only the
// pivot's upper bound sees it. One triangle alone (a flipped word) never reaches the state either: the step
// repairs it or computes that entry afresh from its mirror.
TEST(JointFilterRejection, ANonFiniteCovarianceEntryIsRepairedOrOverwritten) {
  const auto params = paper_params();
  const auto fresh = joint_filter_reset(params, 0.1);
  const double inf = std::numeric_limits<double>::infinity();
  const struct {
    int i, j;
    double v;
  } cases[] = {{2, 5, inf}, {5, 2, kNaN}, {0, 6, -inf}, {6, 6, inf}, {3, 3, kNaN}, {1, 4, kNaN}};
  for (const auto& c : cases) {
    auto s = joint_filter_reset(params, 0.1);
    s.P(c.i, c.j) = s.P(c.j, c.i) = c.v;
    const auto out = joint_filter_step(s, params, at_rest(0.1), 0.001);
    EXPECT_TRUE(out.flags & kCovarianceRepaired) << c.i << ", " << c.j;
    EXPECT_EQ(s.rejected.covariance_repairs, 1u) << c.i << ", " << c.j;
    EXPECT_EQ(s.P, fresh.P) << c.i << ", " << c.j;
    for (const bool predict_only : {false, true}) {
      auto one = joint_filter_reset(params, 0.1);
      one.P(c.i, c.j) = c.v;
      one.P(c.j, c.i) = fresh.P(c.j, c.i);
      if (predict_only) {
        joint_filter_predict(one, params, 0.0, 0.001);
      } else {
        joint_filter_step(one, params, at_rest(0.1), 0.001);
      }
      EXPECT_TRUE(one.P.allFinite()) << c.i << ", " << c.j << (predict_only ? " predict" : " step");
      EXPECT_TRUE(one.P == one.P.transpose()) << c.i << ", " << c.j << (predict_only ? " predict" : " step");
    }
  }
}

// The filter's arrays are copied in and out as they are stored (scalar_update.hpp's load/store): that reads P the
// right way round because P stays exactly symmetric, every entry computed once and mirrored. In motion (the
// accelerometer's bias frozen) and at rest, in both precisions.
template <typename S>
void expect_exactly_symmetric_over_a_swing() {
  JointFilterParams<S> params;
  auto s = joint_filter_reset(params, S(0));
  for (int k = 0; k < 3000; ++k) {
    const double t = 1e-3 * k;
    const double theta = k < 2000 ? 0.5 * std::sin(3.0 * t) : 0.5 * std::sin(6.0);
    const double rate = k < 2000 ? 1.5 * std::cos(3.0 * t) : 0.0;
    JointFilterInput<S> in;
    in.imu.gyro_z_rad_per_s = static_cast<float>(rate);
    in.imu.accel_x_m_per_s2 = static_cast<float>(-9.80665 * std::sin(theta));
    in.imu.accel_y_m_per_s2 = static_cast<float>(9.80665 * std::cos(theta));
    joint_filter_step(s, params, in, S(0.001));
    ASSERT_TRUE(s.P == s.P.transpose()) << "step " << k;
  }
  EXPECT_EQ(s.rejected.covariance_repairs, 0u);
}

TEST(JointFilter, CovarianceStaysExactlySymmetric) {
  expect_exactly_symmetric_over_a_swing<float>();
  expect_exactly_symmetric_over_a_swing<double>();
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
  pf.accel_from_disturbance_per_s2 = 4.0f;
  pf.initial_disturbance_sigma_rad = 0.1f;
  pf.disturbance_walk_rad_per_sqrt_s = 0.02f;
  pf.unmodelled_accel_walk_rad_per_s2_per_sqrt_s = 20.0f;
  pf.unmodelled_accel_time_constant_s = 0.05f;
  pf.initial_accel_bias_sigma_m_per_s2 = 0.2f;
  pf.accel_bias_walk_m_per_s2_per_sqrt_s = 1e-4f;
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
  for (int i = 0; i < kJointStates; ++i) EXPECT_NEAR(static_cast<double>(sf.x(i)), sd.x(i), 1e-6) << i;
  EXPECT_NEAR(static_cast<double>(sf.P(0, 0)), sd.P(0, 0), 1e-6 * sd.P(0, 0) * 10.0);
}

}  // namespace
}  // namespace softjoint::estimation
