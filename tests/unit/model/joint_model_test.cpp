#include "softjoint/model/joint_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

namespace softjoint::model {
namespace {

JointParams example_params() {
  JointParams p;
  p.inertia_kg_m2 = 0.05;
  p.damping_Nm_s_per_rad = 0.8;
  p.stiffness_Nm_per_rad = 25.0;
  p.alpha1_rad = 0.1;
  p.alpha2_rad_per_kPa = 0.012;
  p.alpha3_rad_per_kPa = -0.018;
  p.pressure_pole_per_s = 12.0;
  p.pressure_gain_per_s = 11.0;
  return p;
}

DiscreteModel<double> discrete(const JointParams& p, double dt, Discretization method) {
  DiscreteModel<double> d{};
  EXPECT_EQ(discretize(continuous_model(p), dt, method, &d), DiscretizeStatus::kOk);
  return d;
}

TEST(JointModel, ContinuousMatricesMatchHandDerivation) {
  const ContinuousModel m = continuous_model(example_params());
  // Row 0 from Eq. 7: thetaddot = (-K_d thetadot - K_s a2 P0 - K_s a3 P1 + K_s a2 PD0 + K_s a3 PD1) / I
  StateMatrix<double> a_expected;
  a_expected << -0.8 / 0.05, 0, -25 * 0.012 / 0.05, 25 * 0.018 / 0.05,  //
      1, 0, 0, 0,                                                      //
      0, 0, -12, 0,                                                    //
      0, 0, 0, -12;
  InputMatrix<double> b_expected;
  b_expected << 25 * 0.012 / 0.05, -25 * 0.018 / 0.05,  //
      0, 0,                                             //
      11, 0,                                            //
      0, 11;
  EXPECT_TRUE(m.A.isApprox(a_expected, 1e-14)) << m.A;
  EXPECT_TRUE(m.B.isApprox(b_expected, 1e-14)) << m.B;
  EXPECT_DOUBLE_EQ(m.A(kThetaDot, kP0), -6.0);
  EXPECT_DOUBLE_EQ(m.B(kThetaDot, 1), -9.0);
}

TEST(JointModel, StateMatrixIsSingularButSystemIsControllable) {
  const ContinuousModel m = continuous_model(example_params());
  EXPECT_DOUBLE_EQ(m.A.determinant(), 0.0);
  EXPECT_TRUE(is_controllable(m.A, m.B));
}

TEST(JointModel, ControllabilityCheckRejectsAnUncontrollablePair) {
  ContinuousModel m = continuous_model(example_params());
  m.B.row(kP1).setZero();  // P_1 can no longer be driven
  EXPECT_FALSE(is_controllable(m.A, m.B));
  m = continuous_model(example_params());
  m.B.setZero();
  EXPECT_FALSE(is_controllable(m.A, m.B));
}

// Raising P_D0 alone must move theta in the direction of sign(alpha_2) (ERRATA.md item 3).
void expect_pd0_step_moves_theta_with_alpha2(double alpha2, double alpha3, Discretization method) {
  JointParams p = example_params();
  p.alpha2_rad_per_kPa = alpha2;
  p.alpha3_rad_per_kPa = alpha3;
  const DiscreteModel<double> d = discrete(p, 1.0 / 300.0, method);
  StateVector<double> x = StateVector<double>::Zero();
  const InputVector<double> u(10.0, 0.0);
  for (int k = 0; k < 150; ++k) x = d.step(x, u);
  EXPECT_GT(x(kTheta) * alpha2, 0.0) << "theta=" << x(kTheta);
  EXPECT_GT(std::abs(x(kTheta)), 1e-3);
}

TEST(JointModel, RaisingDesiredPressureZeroMovesThetaWithSignOfAlpha2) {
  for (Discretization method : {Discretization::kTustin, Discretization::kZeroOrderHold}) {
    expect_pd0_step_moves_theta_with_alpha2(0.015, -0.015, method);
    expect_pd0_step_moves_theta_with_alpha2(-0.015, 0.015, method);
  }
}

TEST(JointModel, BothDiscretizationsPreserveThePressureDcGain) {
  const JointParams p = example_params();
  for (Discretization method : {Discretization::kTustin, Discretization::kZeroOrderHold}) {
    const DiscreteModel<double> d = discrete(p, 0.01, method);
    // The pressure subsystem is stable: its discrete DC gain (1 - ad)^-1 bd must equal b/a.
    const double ad = d.Ad(kP0, kP0);
    const double bd = d.Bd(kP0, 0);
    EXPECT_NEAR(bd / (1.0 - ad), p.pressure_gain_per_s / p.pressure_pole_per_s, 1e-12);
    // With the pressures settled, thetadot settles at the continuous-time value.
    StateVector<double> x = StateVector<double>::Zero();
    const InputVector<double> u(4.0, -3.0);
    for (int k = 0; k < 5000; ++k) x = d.step(x, u);
    const double pressure_gap_kPa = p.alpha2_rad_per_kPa * 4.0 * (1.0 - 11.0 / 12.0) +
                                    p.alpha3_rad_per_kPa * -3.0 * (1.0 - 11.0 / 12.0);
    const double thetadot_ss = p.stiffness_Nm_per_rad * pressure_gap_kPa / p.damping_Nm_s_per_rad;
    EXPECT_NEAR(x(kThetaDot), thetadot_ss, 1e-9);
  }
}

TEST(JointModel, TustinAndZohAgreeToSecondOrderAsDtShrinks) {
  const JointParams p = example_params();
  double previous_error = 0.0;
  for (double dt : {0.01, 0.005, 0.0025, 0.00125}) {
    const DiscreteModel<double> t = discrete(p, dt, Discretization::kTustin);
    const DiscreteModel<double> z = discrete(p, dt, Discretization::kZeroOrderHold);
    const double error = (t.Ad - z.Ad).norm() + (t.Bd - z.Bd).norm();
    // Both expand as I + A dt + A^2 dt^2 / 2 + O(dt^3) (and Bd as B dt + A B dt^2 / 2 + O(dt^3)).
    EXPECT_LT((t.Ad - StateMatrix<double>::Identity() - continuous_model(p).A * dt).norm(), 2e3 * dt * dt);
    if (previous_error > 0.0) {
      // Agreement through the second-order terms leaves an O(dt^3) difference: halving dt divides it by 8.
      EXPECT_GT(previous_error / error, 7.0) << "dt=" << dt;
      EXPECT_LT(previous_error / error, 8.5) << "dt=" << dt;
    }
    previous_error = error;
  }
}

TEST(JointModel, ZeroOrderHoldMatchesTheClosedFormForThePressureStates) {
  const JointParams p = example_params();
  const double dt = 0.004;
  const DiscreteModel<double> z = discrete(p, dt, Discretization::kZeroOrderHold);
  const double a = p.pressure_pole_per_s;
  EXPECT_NEAR(z.Ad(kP0, kP0), std::exp(-a * dt), 1e-14);
  EXPECT_NEAR(z.Bd(kP0, 0), p.pressure_gain_per_s / a * (1.0 - std::exp(-a * dt)), 1e-14);
  EXPECT_DOUBLE_EQ(z.Ad(kTheta, kTheta), 1.0);  // the singular direction stays an exact integrator
}

TEST(JointModel, TustinMatchesTheClosedFormForThePressureStates) {
  const JointParams p = example_params();
  const double dt = 1.0 / 300.0;
  const DiscreteModel<double> t = discrete(p, dt, Discretization::kTustin);
  const double a = p.pressure_pole_per_s;
  EXPECT_NEAR(t.Ad(kP0, kP0), (1.0 - a * dt / 2) / (1.0 + a * dt / 2), 1e-14);
  EXPECT_NEAR(t.Bd(kP0, 0), p.pressure_gain_per_s * dt / (1.0 + a * dt / 2), 1e-14);
  EXPECT_DOUBLE_EQ(t.Ad(kTheta, kTheta), 1.0);
  EXPECT_DOUBLE_EQ(t.dt_s, dt);
}

TEST(JointModel, DiscretizeRejectsBadSteps) {
  DiscreteModel<double> d{};
  const ContinuousModel m = continuous_model(example_params());
  EXPECT_EQ(discretize(m, 0.0, Discretization::kTustin, &d), DiscretizeStatus::kNonPositiveStep);
  EXPECT_EQ(discretize(m, -1e-3, Discretization::kZeroOrderHold, &d), DiscretizeStatus::kNonPositiveStep);
  EXPECT_EQ(discretize(m, std::nan(""), Discretization::kTustin, &d), DiscretizeStatus::kNonPositiveStep);
  // A pole at exactly +2/dt makes (I - A dt/2) singular.
  ContinuousModel unstable = m;
  unstable.A(kP0, kP0) = 2.0 / 0.01;
  EXPECT_EQ(discretize(unstable, 0.01, Discretization::kTustin, &d), DiscretizeStatus::kSingular);
}

TEST(JointModel, CastKeepsTheMatrices) {
  const DiscreteModel<double> d = discrete(example_params(), 1e-3, Discretization::kTustin);
  const DiscreteModel<float> f = d.cast<float>();
  EXPECT_TRUE(f.Ad.isApprox(d.Ad.cast<float>()));
  EXPECT_FLOAT_EQ(f.dt_s, 1e-3f);
}

TEST(JointModelParams, ValidationNamesTheFirstBadParameter) {
  EXPECT_EQ(validate(example_params()), ParamsStatus::kOk);
  EXPECT_EQ(validate(JointParams{}), ParamsStatus::kOk);
  auto with = [](auto mutate) {
    JointParams p = example_params();
    mutate(p);
    return validate(p);
  };
  EXPECT_EQ(with([](JointParams& p) { p.inertia_kg_m2 = 0; }), ParamsStatus::kNonPositiveInertia);
  EXPECT_EQ(with([](JointParams& p) { p.damping_Nm_s_per_rad = -1; }), ParamsStatus::kNegativeDamping);
  EXPECT_EQ(with([](JointParams& p) { p.stiffness_Nm_per_rad = 0; }), ParamsStatus::kNonPositiveStiffness);
  EXPECT_EQ(with([](JointParams& p) { p.alpha2_rad_per_kPa = p.alpha3_rad_per_kPa = 0; }),
            ParamsStatus::kZeroPressureSlopes);
  EXPECT_EQ(with([](JointParams& p) { p.alpha3_rad_per_kPa = 0.01; }), ParamsStatus::kSameSignPressureSlopes);
  EXPECT_EQ(with([](JointParams& p) { p.pressure_pole_per_s = 0; }), ParamsStatus::kNonPositivePressurePole);
  EXPECT_EQ(with([](JointParams& p) { p.pressure_gain_per_s = -2; }), ParamsStatus::kNonPositivePressureGain);
  EXPECT_EQ(with([](JointParams& p) { p.alpha1_rad = std::nan(""); }), ParamsStatus::kNonFinite);
  EXPECT_STREQ(to_string(ParamsStatus::kNonPositiveInertia), "inertia I must be > 0 kg m^2");
  EXPECT_STREQ(to_string(ParamsStatus::kOk), "ok");
}

}  // namespace
}  // namespace softjoint::model

namespace softjoint::model {
namespace {

TEST(JointModelEquilibriumPlane, MatricesPullThetaTowardsThePressurePlane) {
  JointParams p = example_params();
  const ContinuousModel m = continuous_model(p, ModelStructure::kEquilibriumPlane);
  const double ks_over_i = 25.0 / 0.05;
  EXPECT_DOUBLE_EQ(m.A(kThetaDot, kTheta), -ks_over_i);
  EXPECT_DOUBLE_EQ(m.A(kThetaDot, kThetaDot), -0.8 / 0.05);
  EXPECT_DOUBLE_EQ(m.A(kThetaDot, kP0), ks_over_i * 0.012);
  EXPECT_DOUBLE_EQ(m.A(kThetaDot, kP1), ks_over_i * -0.018);
  EXPECT_DOUBLE_EQ(m.B(kThetaDot, 0), 0.0);
  EXPECT_DOUBLE_EQ(m.B(kP0, 0), 11.0);
  EXPECT_NE(m.A.determinant(), 0.0);  // unlike the paper's form, A is regular
  EXPECT_TRUE(is_controllable(m.A, m.B));
  // The default is the paper's structure.
  EXPECT_TRUE(continuous_model(p).A.isApprox(continuous_model(p, ModelStructure::kPaper).A));
}

TEST(JointModelEquilibriumPlane, SteadyStateAngleIsThePlaneOfTheSettledPressures) {
  const JointParams p = example_params();
  for (Discretization method : {Discretization::kTustin, Discretization::kZeroOrderHold}) {
    DiscreteModel<double> d{};
    ASSERT_EQ(discretize(continuous_model(p, ModelStructure::kEquilibriumPlane), 1.0 / 300.0, method, &d),
              DiscretizeStatus::kOk);
    StateVector<double> x = StateVector<double>::Zero();
    const InputVector<double> u(40.0, 10.0);
    for (int k = 0; k < 3000; ++k) x = d.step(x, u);
    const double gain = p.pressure_gain_per_s / p.pressure_pole_per_s;
    // The state's angle is theta - alpha_1: the plane without its offset.
    EXPECT_NEAR(x(kTheta), p.alpha2_rad_per_kPa * 40.0 * gain + p.alpha3_rad_per_kPa * 10.0 * gain, 1e-9);
    EXPECT_NEAR(x(kThetaDot), 0.0, 1e-9);
  }
}

}  // namespace
}  // namespace softjoint::model
