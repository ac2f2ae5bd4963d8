#include "softjoint/control/stiffness_targets.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace softjoint::control {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// The model's steady-state plane, written out here independently of the code under test.
double plane_rad(const model::JointParams& j, double p0_kPa, double p1_kPa) {
  return j.alpha1_rad + j.alpha2_rad_per_kPa * p0_kPa + j.alpha3_rad_per_kPa * p1_kPa;
}

model::JointParams joint(double alpha1, double alpha2, double alpha3) {
  model::JointParams j;
  j.alpha1_rad = alpha1;
  j.alpha2_rad_per_kPa = alpha2;
  j.alpha3_rad_per_kPa = alpha3;
  return j;
}

// Wide limits so that nothing is clamped in the plane tests.
StiffnessLimits wide_limits() {
  StiffnessLimits l;
  l.stiffness_pressure_min_kPa = 0.0;
  l.stiffness_pressure_max_kPa = 400.0;
  l.pressure_min_kPa = -400.0;
  l.pressure_max_kPa = 400.0;
  return l;
}

StiffnessTargetParams<double> default_params(const model::JointParams& j, const StiffnessLimits& l) {
  StiffnessTargetParams<double> p;
  EXPECT_EQ(make_stiffness_target_params(j, l, &p), StiffnessParamsStatus::kOk);
  return p;
}

PressureTargets<double> targets(const StiffnessTargetParams<double>& p, double theta_goal, double ps) {
  PressureTargets<double> t;
  EXPECT_EQ(compute_pressure_targets(p, theta_goal, ps, &t), StiffnessTargetStatus::kOk);
  return t;
}

TEST(StiffnessTargets, DefaultSlopeIsTheInverseOfThePlaneSlopes) {
  const StiffnessTargetParams<double> p = default_params(joint(0.0, 0.012, -0.018), wide_limits());
  EXPECT_DOUBLE_EQ(p.slope_positive_kPa_per_rad, 1.0 / -0.018);  // negative: lowers the inside bladder
  EXPECT_DOUBLE_EQ(p.slope_negative_kPa_per_rad, -1.0 / 0.012);
}

// alpha_2 = -alpha_3: plane(P_T0, P_T1) = theta_goal + alpha_1, for both signs of theta_goal and any P_S.
TEST(StiffnessTargets, SymmetricSlopesPutTheTargetsOnTheGoalPlusOffset) {
  const model::JointParams j = joint(0.1, 0.015, -0.015);
  const StiffnessTargetParams<double> p = default_params(j, wide_limits());
  for (double goal_deg : {-75.0, -30.0, -1e-3, 0.0, 1e-3, 30.0, 60.0}) {
    for (double ps : {0.0, 40.0, 69.0, 137.9}) {
      const PressureTargets<double> t = targets(p, goal_deg * kDeg, ps);
      EXPECT_NEAR(plane_rad(j, t.p_t0_kPa, t.p_t1_kPa), goal_deg * kDeg + 0.1, 1e-12)
          << goal_deg << " " << ps;
      EXPECT_FALSE(t.clamped());
    }
  }
}

// In general: plane(P_T0, P_T1) - plane(P_S, P_S) = theta_goal exactly, i.e. the targets lie on the plane
// shifted by alpha_1 + (alpha_2 + alpha_3) P_S; also with the alphas' signs swapped.
TEST(StiffnessTargets, TargetsMoveThePlaneAngleByExactlyTheGoal) {
  for (const model::JointParams& j :
       {joint(0.05, 0.012, -0.018), joint(-0.2, 0.02, -0.011), joint(0.0, -0.014, 0.016)}) {
    const StiffnessTargetParams<double> p = default_params(j, wide_limits());
    for (double goal_deg : {-60.0, -12.5, 0.0, 7.0, 45.0}) {
      for (double ps : {10.0, 60.0, 120.0}) {
        const PressureTargets<double> t = targets(p, goal_deg * kDeg, ps);
        const double offset = j.alpha1_rad + (j.alpha2_rad_per_kPa + j.alpha3_rad_per_kPa) * ps;
        EXPECT_NEAR(plane_rad(j, t.p_t0_kPa, t.p_t1_kPa) - plane_rad(j, ps, ps), goal_deg * kDeg, 1e-12);
        EXPECT_NEAR(plane_rad(j, t.p_t0_kPa, t.p_t1_kPa), goal_deg * kDeg + offset, 1e-12);
      }
    }
  }
}

// Eq. 14's structure: the outside bladder gets P_S, the inside one (1 for theta >= 0, 0 otherwise) is
// lowered.
TEST(StiffnessTargets, InsideBladderIsLoweredOutsideGetsTheStiffnessPressure) {
  const StiffnessTargetParams<double> p = default_params(joint(0.0, 0.015, -0.015), wide_limits());
  PressureTargets<double> t = targets(p, 30.0 * kDeg, 100.0);
  EXPECT_EQ(t.p_t0_kPa, 100.0);
  EXPECT_LT(t.p_t1_kPa, 100.0);
  t = targets(p, -30.0 * kDeg, 100.0);
  EXPECT_EQ(t.p_t1_kPa, 100.0);
  EXPECT_LT(t.p_t0_kPa, 100.0);
  t = targets(p, 0.0, 100.0);
  EXPECT_EQ(t.p_t0_kPa, 100.0);
  EXPECT_EQ(t.p_t1_kPa, 100.0);
}

// ISSUE 2 item 8: with |alpha| = 0.015 rad/kPa, 60 deg needs P_0 - P_1 of about 70 kPa.
TEST(StiffnessTargets, SixtyDegreesWithPointZeroOneFiveNeedsSeventyKilopascals) {
  const StiffnessTargetParams<double> p = default_params(joint(0.0, 0.015, -0.015), StiffnessLimits{});
  PressureTargets<double> t = targets(p, 60.0 * kDeg, 100.0);
  EXPECT_NEAR(t.p_t0_kPa - t.p_t1_kPa, (kPi / 3.0) / 0.015, 1e-9);  // 69.81 kPa
  EXPECT_GT(t.p_t0_kPa - t.p_t1_kPa, 69.0);
  EXPECT_LT(t.p_t0_kPa - t.p_t1_kPa, 71.0);
  t = targets(p, -60.0 * kDeg, 100.0);
  EXPECT_NEAR(t.p_t0_kPa - t.p_t1_kPa, -(kPi / 3.0) / 0.015, 1e-9);
  EXPECT_FALSE(t.clamped());
}

TEST(StiffnessTargets, ExplicitSlopeOverridesTheDefaultForBothSigns) {
  StiffnessTargetParams<double> p;
  ASSERT_EQ(make_stiffness_target_params(-50.0, wide_limits(), &p), StiffnessParamsStatus::kOk);
  PressureTargets<double> t = targets(p, 0.5, 80.0);
  EXPECT_DOUBLE_EQ(t.p_t0_kPa, 80.0);
  EXPECT_DOUBLE_EQ(t.p_t1_kPa, 80.0 - 25.0);
  t = targets(p, -0.5, 80.0);
  EXPECT_DOUBLE_EQ(t.p_t0_kPa, 80.0 - 25.0);
  EXPECT_DOUBLE_EQ(t.p_t1_kPa, 80.0);
  // The default for |alpha| = 0.015 would be -66.7 kPa/rad, so the override is visible.
  const StiffnessTargetParams<double> d = default_params(joint(0.0, 0.015, -0.015), wide_limits());
  EXPECT_NE(targets(d, 0.5, 80.0).p_t1_kPa, 55.0);
  // M = 0 is allowed (both bladders at P_S, the paper's "no correction").
  ASSERT_EQ(make_stiffness_target_params(0.0, wide_limits(), &p), StiffnessParamsStatus::kOk);
  t = targets(p, 1.0, 80.0);
  EXPECT_EQ(t.p_t0_kPa, 80.0);
  EXPECT_EQ(t.p_t1_kPa, 80.0);
}

TEST(StiffnessTargets, TargetsAreClampedToThePressureLimitsAndFlagged) {
  const StiffnessLimits limits;  // P in [0, 137.9] kPa
  const StiffnessTargetParams<double> p = default_params(joint(0.0, 0.015, -0.015), limits);
  // P_S = 50 kPa, 60 deg: P_T1 = 50 - 69.8 = -19.8 kPa -> 0.
  PressureTargets<double> t = targets(p, 60.0 * kDeg, 50.0);
  EXPECT_EQ(t.p_t0_kPa, 50.0);
  EXPECT_EQ(t.p_t1_kPa, 0.0);
  EXPECT_FALSE(t.clamped_t0);
  EXPECT_TRUE(t.clamped_t1);
  EXPECT_TRUE(t.clamped());
  t = targets(p, -60.0 * kDeg, 50.0);
  EXPECT_EQ(t.p_t0_kPa, 0.0);
  EXPECT_TRUE(t.clamped_t0);
  EXPECT_FALSE(t.clamped_t1);
  // A positive explicit M raises the inside target past P_max.
  StiffnessTargetParams<double> up;
  ASSERT_EQ(make_stiffness_target_params(+100.0, limits, &up), StiffnessParamsStatus::kOk);
  t = targets(up, 1.0, 120.0);
  EXPECT_EQ(t.p_t1_kPa, 137.9);
  EXPECT_TRUE(t.clamped_t1);
}

TEST(StiffnessTargets, BadInputsAreRefusedAndTheOutputLeftAlone) {
  StiffnessLimits limits;
  limits.stiffness_pressure_min_kPa = 20.0;
  limits.stiffness_pressure_max_kPa = 120.0;
  const StiffnessTargetParams<double> p = default_params(joint(0.0, 0.015, -0.015), limits);
  PressureTargets<double> t;
  t.p_t0_kPa = 11.0;
  t.p_t1_kPa = 22.0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(compute_pressure_targets(p, 0.1, 19.9, &t), StiffnessTargetStatus::kStiffnessPressureOutOfRange);
  EXPECT_EQ(compute_pressure_targets(p, 0.1, 120.1, &t), StiffnessTargetStatus::kStiffnessPressureOutOfRange);
  EXPECT_EQ(compute_pressure_targets(p, nan, 50.0, &t), StiffnessTargetStatus::kNonFiniteInput);
  EXPECT_EQ(compute_pressure_targets(p, 0.1, inf, &t), StiffnessTargetStatus::kNonFiniteInput);
  EXPECT_EQ(compute_pressure_targets(p, 0.1, nan, &t), StiffnessTargetStatus::kNonFiniteInput);
  EXPECT_EQ(t.p_t0_kPa, 11.0);
  EXPECT_EQ(t.p_t1_kPa, 22.0);
  // The ends of the P_S range are accepted.
  EXPECT_EQ(compute_pressure_targets(p, 0.1, 20.0, &t), StiffnessTargetStatus::kOk);
  EXPECT_EQ(compute_pressure_targets(p, 0.1, 120.0, &t), StiffnessTargetStatus::kOk);
  EXPECT_NE(std::string(to_string(StiffnessTargetStatus::kStiffnessPressureOutOfRange)).find("refused"),
            std::string::npos);
}

TEST(StiffnessTargets, ConfigurationIsValidatedWithAReason) {
  StiffnessTargetParams<double> p;
  p.slope_positive_kPa_per_rad = 12345.0;  // sentinel: a refused configuration must not be written
  EXPECT_EQ(make_stiffness_target_params(joint(0.0, 0.015, 0.015), StiffnessLimits{}, &p),
            StiffnessParamsStatus::kInvalidJointModel);
  EXPECT_EQ(make_stiffness_target_params(std::numeric_limits<double>::quiet_NaN(), StiffnessLimits{}, &p),
            StiffnessParamsStatus::kNonFinite);
  StiffnessLimits l;
  l.pressure_max_kPa = std::numeric_limits<double>::infinity();
  EXPECT_EQ(make_stiffness_target_params(-10.0, l, &p), StiffnessParamsStatus::kNonFinite);
  l = StiffnessLimits{};
  l.pressure_min_kPa = 137.9;
  EXPECT_EQ(make_stiffness_target_params(-10.0, l, &p), StiffnessParamsStatus::kEmptyPressureRange);
  l = StiffnessLimits{};
  l.stiffness_pressure_min_kPa = 100.0;
  l.stiffness_pressure_max_kPa = 90.0;
  EXPECT_EQ(make_stiffness_target_params(-10.0, l, &p), StiffnessParamsStatus::kEmptyStiffnessRange);
  l = StiffnessLimits{};
  l.stiffness_pressure_max_kPa = 150.0;
  EXPECT_EQ(make_stiffness_target_params(joint(0.0, 0.015, -0.015), l, &p),
            StiffnessParamsStatus::kStiffnessRangeOutsideLimits);
  l = StiffnessLimits{};
  l.stiffness_pressure_min_kPa = -1.0;
  EXPECT_EQ(make_stiffness_target_params(-10.0, l, &p), StiffnessParamsStatus::kStiffnessRangeOutsideLimits);
  EXPECT_EQ(p.slope_positive_kPa_per_rad, 12345.0);
  EXPECT_STRNE(to_string(StiffnessParamsStatus::kEmptyPressureRange),
               to_string(StiffnessParamsStatus::kEmptyStiffnessRange));
  EXPECT_STREQ(to_string(StiffnessParamsStatus::kOk), "ok");
}

TEST(StiffnessTargets, FloatAgreesWithDouble) {
  const StiffnessTargetParams<double> p = default_params(joint(0.02, 0.012, -0.018), StiffnessLimits{});
  const StiffnessTargetParams<float> pf = p.cast<float>();
  ASSERT_EQ(validate(pf), StiffnessParamsStatus::kOk);
  for (double goal : {-1.0, -0.3, 0.0, 0.4, 1.2}) {
    const PressureTargets<double> t = targets(p, goal, 90.0);
    PressureTargets<float> tf;
    ASSERT_EQ(compute_pressure_targets(pf, static_cast<float>(goal), 90.0f, &tf), StiffnessTargetStatus::kOk);
    EXPECT_NEAR(static_cast<double>(tf.p_t0_kPa), t.p_t0_kPa, 1e-4);
    EXPECT_NEAR(static_cast<double>(tf.p_t1_kPa), t.p_t1_kPa, 1e-4);
    EXPECT_EQ(tf.clamped(), t.clamped());
  }
}

}  // namespace
}  // namespace softjoint::control
