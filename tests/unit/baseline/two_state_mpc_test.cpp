#include "softjoint/control/baseline/two_state_mpc.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <random>

namespace softjoint::control::baseline {
namespace {

model::JointParams joint() {
  model::JointParams p;
  p.inertia_kg_m2 = 0.19;
  p.damping_Nm_s_per_rad = 2.2;
  p.stiffness_Nm_per_rad = 33.6;
  p.alpha1_rad = 0.06;
  p.alpha2_rad_per_kPa = 0.009;
  p.alpha3_rad_per_kPa = -0.0086;
  return p;
}

constexpr double kDt = 0.003;

// Plain 2-state plant with the model's own dynamics, integrated finely.
struct Plant2 {
  double theta = 0, thetadot = 0;
  void step(double theta_e, double dt) {
    const model::JointParams p = joint();
    for (int i = 0; i < 30; ++i) {
      const double acc = (p.stiffness_Nm_per_rad * (theta_e - theta) - p.damping_Nm_s_per_rad * thetadot) /
                         p.inertia_kg_m2;
      thetadot += acc * dt / 30;
      theta += thetadot * dt / 30;
    }
  }
};

template <typename Scalar>
bool satisfies_constraints(const TwoStateSolution<Scalar, 20>& s, double prev, const TwoStateLimits& l, double tol) {
  double before = prev;
  for (int k = 0; k < 20; ++k) {
    const double u = static_cast<double>(s.inputs(k));
    if (u < l.theta_min_rad - tol || u > l.theta_max_rad + tol) return false;
    if (std::abs(u - before) > l.step_max_rad + tol) return false;
    before = u;
  }
  return true;
}

TEST(TwoStateMpc, ConfigurationIsValidated) {
  TwoStateMpc<double> mpc;
  EXPECT_EQ(mpc.configure(joint(), kDt, {}, {}, {}), TwoStateConfigStatus::kOk);
  EXPECT_TRUE(mpc.configured());
  model::JointParams bad = joint();
  bad.inertia_kg_m2 = 0;
  EXPECT_EQ(mpc.configure(bad, kDt, {}, {}, {}), TwoStateConfigStatus::kInvalidJointModel);
  EXPECT_FALSE(mpc.configured());  // a failed configure never leaves the previous (partly rebuilt) solver armed
  EXPECT_EQ(mpc.configure(joint(), 0.0, {}, {}, {}), TwoStateConfigStatus::kBadStep);
  TwoStateWeights w;
  w.angle_per_rad2 = -1;
  EXPECT_EQ(mpc.configure(joint(), kDt, w, {}, {}), TwoStateConfigStatus::kBadWeights);
  TwoStateLimits l;
  l.theta_min_rad = 1.0;
  l.theta_max_rad = 0.5;
  EXPECT_EQ(mpc.configure(joint(), kDt, {}, l, {}), TwoStateConfigStatus::kBadLimits);
  TwoStateSettings s;
  s.relaxation = 2.5;
  EXPECT_EQ(mpc.configure(joint(), kDt, {}, {}, s), TwoStateConfigStatus::kBadSettings);
  EXPECT_STREQ(to_string(TwoStateConfigStatus::kBadStep), "MPC step must be a positive number of seconds");
  // validate() gives the same verdicts without touching a solver.
  EXPECT_EQ(TwoStateMpc<float>::validate(joint(), kDt, {}, {}, {}), TwoStateConfigStatus::kOk);
  EXPECT_EQ(TwoStateMpc<float>::validate(bad, kDt, {}, {}, {}), TwoStateConfigStatus::kInvalidJointModel);
  EXPECT_EQ(TwoStateMpc<float>::validate(joint(), kDt, w, {}, {}), TwoStateConfigStatus::kBadWeights);
  EXPECT_EQ(TwoStateMpc<float>::validate(joint(), kDt, {}, l, {}), TwoStateConfigStatus::kBadLimits);
  EXPECT_EQ(TwoStateMpc<float>::validate(joint(), kDt, {}, {}, s), TwoStateConfigStatus::kBadSettings);
}

TEST(TwoStateMpc, PressureSplitPutsThePlaneAtTheEquilibriumAngle) {
  const model::JointParams p = joint();
  for (float theta_e : {-0.8f, -0.2f, 0.0f, 0.5f}) {
    const PressurePair pd = pressures_for_equilibrium_angle(p, theta_e, 69.0f, 0.0f, 137.9f);
    const double plane = p.alpha1_rad + p.alpha2_rad_per_kPa * double{pd.p_d0_kPa} + p.alpha3_rad_per_kPa * double{pd.p_d1_kPa};
    EXPECT_NEAR(plane, theta_e, 1e-5);
    // The split is symmetric around P_S: the sum, and so the stiffness, stays put.
    EXPECT_NEAR(pd.p_d0_kPa + pd.p_d1_kPa, 138.0f, 1e-3);
  }
  const PressurePair clamped = pressures_for_equilibrium_angle(p, 1.2f, 20.0f, 0.0f, 137.9f);
  EXPECT_EQ(clamped.p_d1_kPa, 0.0f);
}

// With every constraint inactive the solution is the unconstrained minimizer -H^-1 g, in closed form.
TEST(TwoStateMpc, UnconstrainedSolutionMatchesTheClosedForm) {
  TwoStateMpc<double> mpc;
  TwoStateLimits l;
  l.step_max_rad = 10.0;
  l.theta_min_rad = -10.0;
  l.theta_max_rad = 10.0;
  TwoStateSettings s;
  s.max_iterations = 5000;
  ASSERT_EQ(mpc.configure(joint(), kDt, {}, l, s), TwoStateConfigStatus::kOk);
  const auto& sol = mpc.solve(0.1, 0.0, 0.1, 0.15);
  // Rebuild the QP independently by simulating unit inputs.
  const model::JointParams p = joint();
  const double ks = p.stiffness_Nm_per_rad / p.inertia_kg_m2;
  Eigen::Matrix2d a;
  a << -p.damping_Nm_s_per_rad / p.inertia_kg_m2, -ks, 1, 0;
  const Eigen::Matrix2d left = Eigen::Matrix2d::Identity() - a * kDt / 2;
  const Eigen::Matrix2d ad = left.inverse() * (Eigen::Matrix2d::Identity() + a * kDt / 2);
  const Eigen::Vector2d bd = left.inverse() * Eigen::Vector2d(ks, 0) * kDt;
  Eigen::Matrix<double, 20, 20> gt, gr;
  Eigen::Matrix<double, 20, 1> ft, fr;
  for (int j = -1; j < 20; ++j) {
    Eigen::Vector2d x(0.0, 0.1);
    if (j >= 0) x.setZero();
    for (int k = 0; k < 20; ++k) {
      x = ad * x + bd * (k == j ? 1.0 : 0.0);
      if (j < 0) {
        fr(k) = x(0);
        ft(k) = x(1);
      } else {
        gr(k, j) = x(0);
        gt(k, j) = x(1);
      }
    }
  }
  const TwoStateWeights w;
  Eigen::Matrix<double, 20, 20> h = 2 * (w.angle_per_rad2 * gt.transpose() * gt + w.velocity_per_rad2_s2 * gr.transpose() * gr);
  h.diagonal().array() += 2 * w.input_per_rad2;
  const Eigen::Matrix<double, 20, 1> g =
      2 * (w.angle_per_rad2 * gt.transpose() * (ft.array() - 0.15).matrix() + w.velocity_per_rad2_s2 * gr.transpose() * fr -
           w.input_per_rad2 * Eigen::Matrix<double, 20, 1>::Constant(0.15));
  const Eigen::Matrix<double, 20, 1> exact = -h.llt().solve(g);
  EXPECT_LT((sol.inputs - exact).cwiseAbs().maxCoeff(), 1e-5) << sol.inputs.transpose() << "\n" << exact.transpose();
}

TEST(TwoStateMpc, HardConstraintsHoldAtEveryIterationCap) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> angle(-1.5, 1.5), rate(-3, 3);
  const TwoStateLimits limits;
  for (int cap = 1; cap <= 30; ++cap) {
    TwoStateSettings s;
    s.max_iterations = cap;
    TwoStateMpc<float> mpc;
    ASSERT_EQ(mpc.configure(joint(), kDt, {}, limits, s), TwoStateConfigStatus::kOk);
    for (int trial = 0; trial < 20; ++trial) {
      const double prev = angle(rng);
      const auto& sol = mpc.solve(static_cast<float>(angle(rng)), static_cast<float>(rate(rng)),
                                  static_cast<float>(prev), static_cast<float>(angle(rng) * 0.8));
      // A theta_e[-1] outside the box lets the box win in the first step; judge from the clamped one.
      const double start = std::min(std::max(prev, limits.theta_min_rad - limits.step_max_rad),
                                    limits.theta_max_rad + limits.step_max_rad);
      EXPECT_TRUE(satisfies_constraints(sol, std::min(std::max(start, limits.theta_min_rad - 0.0), limits.theta_max_rad) == start ? start : std::min(std::max(start, limits.theta_min_rad), limits.theta_max_rad), limits, 1e-5))
          << "cap " << cap << " trial " << trial;
    }
  }
}

TEST(TwoStateMpc, NonFiniteInputsHoldThePreviousInput) {
  TwoStateMpc<float> mpc;
  ASSERT_EQ(mpc.configure(joint(), kDt, {}, {}, {}), TwoStateConfigStatus::kOk);
  const auto& sol = mpc.solve(std::nanf(""), 0.0f, 0.3f, 0.5f);
  EXPECT_FLOAT_EQ(sol.first_input_rad, 0.3f);
  EXPECT_EQ(sol.iterations, 0);
}

TEST(TwoStateMpc, ClosedLoopReachesTheGoalWithinTheRateLimit) {
  TwoStateMpc<float> mpc;
  ASSERT_EQ(mpc.configure(joint(), kDt, {}, {}, {}), TwoStateConfigStatus::kOk);
  Plant2 plant;
  float theta_e = 0.0f;
  for (int k = 0; k < 700; ++k) {  // 2.1 s
    const auto& sol = mpc.solve(static_cast<float>(plant.theta), static_cast<float>(plant.thetadot), theta_e, 0.5f);
    EXPECT_LE(std::abs(sol.first_input_rad - theta_e), 0.05f + 1e-6f);
    theta_e = sol.first_input_rad;
    plant.step(theta_e, kDt);
  }
  EXPECT_NEAR(plant.theta, 0.5, 0.01);
  EXPECT_NEAR(theta_e, 0.5f, 0.01f);
}

}  // namespace
}  // namespace softjoint::control::baseline
