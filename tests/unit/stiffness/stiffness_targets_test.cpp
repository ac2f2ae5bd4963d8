#include "softjoint/control/stiffness_targets.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace softjoint::control {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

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

// The plane offset c = alpha_1 + d handed in by the controller; 0.07 rad unless a test says otherwise.
constexpr double kOffset = 0.07;

PressureTargets<double> targets(const StiffnessTargetParams<double>& p, double theta_goal, double ps,
                                double offset = kOffset) {
  PressureTargets<double> t;
  EXPECT_EQ(compute_pressure_targets(p, theta_goal, ps, offset, &t), StiffnessTargetStatus::kOk);
  return t;
}

// The model's steady-state plane with the offset c in place of alpha_1, written out here independently of the
// code under test.
double plane_with_offset(const model::JointParams& j, double c, double p0, double p1) {
  return c + j.alpha2_rad_per_kPa * p0 + j.alpha3_rad_per_kPa * p1;
}

TEST(StiffnessTargets, ModelParamsCarryThePlaneSlopes) {
  const StiffnessTargetParams<double> p = default_params(joint(0.0, 0.012, -0.018), wide_limits());
  EXPECT_TRUE(p.consistent());
  EXPECT_DOUBLE_EQ(p.alpha2_rad_per_kPa, 0.012);
  EXPECT_DOUBLE_EQ(p.alpha3_rad_per_kPa, -0.018);
}

// Consistent targets: plane(P_T0, P_T1) with the offset c is exactly theta_goal, for both sides of the balanced
// angle, any P_S, any offset and either sign convention of the alphas. This is what makes offset-free control
// possible: the pressure cost then pulls towards the same steady state as the angle cost.
TEST(StiffnessTargets, TargetsLieOnThePlaneThroughTheGoal) {
  for (const model::JointParams& j :
       {joint(0.05, 0.012, -0.018), joint(-0.2, 0.02, -0.011), joint(0.0, -0.014, 0.016)}) {
    const StiffnessTargetParams<double> p = default_params(j, wide_limits());
    for (double goal_deg : {-60.0, -12.5, 0.0, 7.0, 45.0}) {
      for (double ps : {10.0, 60.0, 120.0}) {
        for (double c : {-0.1, 0.0, 0.07}) {
          const PressureTargets<double> t = targets(p, goal_deg * kDeg, ps, c);
          EXPECT_NEAR(plane_with_offset(j, c, t.p_t0_kPa, t.p_t1_kPa), goal_deg * kDeg, 1e-12)
              << goal_deg << " " << ps << " " << c;
          EXPECT_FALSE(t.clamped());
        }
      }
    }
  }
}

// Eq. 14's structure around the balanced angle theta_bal = c + (alpha_2 + alpha_3) P_S: the outside bladder
// gets P_S, the inside one (1 above theta_bal, 0 below) is lowered; at theta_bal both get P_S.
TEST(StiffnessTargets, InsideBladderIsLoweredOutsideGetsTheStiffnessPressure) {
  const model::JointParams j = joint(0.0, 0.015, -0.013);
  const StiffnessTargetParams<double> p = default_params(j, wide_limits());
  const double balanced = kOffset + (0.015 - 0.013) * 100.0;
  PressureTargets<double> t = targets(p, 30.0 * kDeg, 100.0);
  EXPECT_EQ(t.p_t0_kPa, 100.0);
  EXPECT_LT(t.p_t1_kPa, 100.0);
  t = targets(p, -30.0 * kDeg, 100.0);
  EXPECT_EQ(t.p_t1_kPa, 100.0);
  EXPECT_LT(t.p_t0_kPa, 100.0);
  t = targets(p, balanced, 100.0);
  EXPECT_NEAR(t.p_t0_kPa, 100.0, 1e-12);
  EXPECT_NEAR(t.p_t1_kPa, 100.0, 1e-12);
  // Just below the balanced angle bladder 0 is the inside one, even though the goal is positive.
  t = targets(p, balanced - 0.01, 100.0);
  EXPECT_EQ(t.p_t1_kPa, 100.0);
  EXPECT_LT(t.p_t0_kPa, 100.0);
}

// With a balanced angle of zero (alpha_2 = -alpha_3, c = 0) this is the paper's Eq. 14 with M = 1/alpha_3:
// with |alpha| = 0.015 rad/kPa, 60 deg needs P_0 - P_1 of about 70 kPa.
TEST(StiffnessTargets, ReducesToTheModelsEq14WhenBalancedAtZero) {
  const StiffnessTargetParams<double> p = default_params(joint(0.0, 0.015, -0.015), StiffnessLimits{});
  PressureTargets<double> t = targets(p, 60.0 * kDeg, 100.0, 0.0);
  EXPECT_DOUBLE_EQ(t.p_t0_kPa, 100.0);
  EXPECT_NEAR(t.p_t1_kPa, 100.0 + (1.0 / -0.015) * (kPi / 3.0), 1e-9);  // M |theta| + P_S
  EXPECT_NEAR(t.p_t0_kPa - t.p_t1_kPa, (kPi / 3.0) / 0.015, 1e-9);    // 69.81 kPa
  t = targets(p, -60.0 * kDeg, 100.0, 0.0);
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
  // The explicit M ignores the plane and its offset (the paper's literal rule), unlike the model's targets.
  EXPECT_FALSE(p.consistent());
  EXPECT_DOUBLE_EQ(targets(p, 0.5, 80.0, -0.3).p_t1_kPa, 55.0);
  const StiffnessTargetParams<double> d = default_params(joint(0.0, 0.015, -0.015), wide_limits());
  EXPECT_NE(targets(d, 0.5, 80.0).p_t1_kPa, 55.0);
  // M = 0 is allowed (both bladders at P_S, the paper's "no correction").
  ASSERT_EQ(make_stiffness_target_params(0.0, wide_limits(), &p), StiffnessParamsStatus::kOk);
  t = targets(p, 1.0, 80.0);
  EXPECT_EQ(t.p_t0_kPa, 80.0);
  EXPECT_EQ(t.p_t1_kPa, 80.0);
}

// The inside bladder cannot go below P_min: it stays there and the outside one rises so that the targets stay
// on the plane (P_S then no longer sets the outside pressure). Only a goal beyond the plane's reach is clamped.
TEST(StiffnessTargets, AtTheLowerLimitTheOutsideBladderRisesToStayOnThePlane) {
  const model::JointParams j = joint(0.0, 0.015, -0.015);
  const StiffnessLimits limits;  // P in [0, 137.9] kPa
  const StiffnessTargetParams<double> p = default_params(j, limits);
  // P_S = 30 kPa, 60 deg: P_T1 would be 30 - 69.8 = -39.8 kPa; it stays at 0 and P_T0 becomes 69.8 kPa.
  PressureTargets<double> t = targets(p, 60.0 * kDeg, 30.0, 0.0);
  EXPECT_EQ(t.p_t1_kPa, 0.0);
  EXPECT_NEAR(t.p_t0_kPa, (kPi / 3.0) / 0.015, 1e-9);
  EXPECT_NEAR(plane_with_offset(j, 0.0, t.p_t0_kPa, t.p_t1_kPa), 60.0 * kDeg, 1e-12);
  EXPECT_FALSE(t.clamped());
  t = targets(p, -60.0 * kDeg, 30.0, 0.0);
  EXPECT_EQ(t.p_t0_kPa, 0.0);
  EXPECT_NEAR(t.p_t1_kPa, (kPi / 3.0) / 0.015, 1e-9);
  EXPECT_FALSE(t.clamped());
  // 2.5 rad needs 166.7 kPa on the outside: beyond P_max, clamped and flagged.
  t = targets(p, 2.5, 30.0, 0.0);
  EXPECT_EQ(t.p_t0_kPa, 137.9);
  EXPECT_EQ(t.p_t1_kPa, 0.0);
  EXPECT_TRUE(t.clamped_t0);
  EXPECT_FALSE(t.clamped_t1);
  EXPECT_TRUE(t.clamped());
}

TEST(StiffnessTargets, ExplicitSlopeTargetsAreClampedToThePressureLimitsAndFlagged) {
  const StiffnessLimits limits;  // P in [0, 137.9] kPa
  StiffnessTargetParams<double> p;
  ASSERT_EQ(make_stiffness_target_params(-66.7, limits, &p), StiffnessParamsStatus::kOk);
  // P_S = 50 kPa, 60 deg: P_T1 = 50 - 69.8 = -19.8 kPa -> 0.
  PressureTargets<double> t = targets(p, 60.0 * kDeg, 50.0);
  EXPECT_EQ(t.p_t0_kPa, 50.0);
  EXPECT_EQ(t.p_t1_kPa, 0.0);
  EXPECT_FALSE(t.clamped_t0);
  EXPECT_TRUE(t.clamped_t1);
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
  EXPECT_EQ(compute_pressure_targets(p, 0.1, 19.9, 0.0, &t), StiffnessTargetStatus::kStiffnessPressureOutOfRange);
  EXPECT_EQ(compute_pressure_targets(p, 0.1, 120.1, 0.0, &t), StiffnessTargetStatus::kStiffnessPressureOutOfRange);
  EXPECT_EQ(compute_pressure_targets(p, nan, 50.0, 0.0, &t), StiffnessTargetStatus::kNonFiniteInput);
  EXPECT_EQ(compute_pressure_targets(p, 0.1, inf, 0.0, &t), StiffnessTargetStatus::kNonFiniteInput);
  EXPECT_EQ(compute_pressure_targets(p, 0.1, nan, 0.0, &t), StiffnessTargetStatus::kNonFiniteInput);
  EXPECT_EQ(compute_pressure_targets(p, 0.1, 50.0, nan, &t), StiffnessTargetStatus::kNonFiniteInput);
  EXPECT_EQ(t.p_t0_kPa, 11.0);
  EXPECT_EQ(t.p_t1_kPa, 22.0);
  // The ends of the P_S range are accepted.
  EXPECT_EQ(compute_pressure_targets(p, 0.1, 20.0, 0.0, &t), StiffnessTargetStatus::kOk);
  EXPECT_EQ(compute_pressure_targets(p, 0.1, 120.0, 0.0, &t), StiffnessTargetStatus::kOk);
  EXPECT_NE(std::string(to_string(StiffnessTargetStatus::kStiffnessPressureOutOfRange)).find("refused"),
            std::string::npos);
}

TEST(StiffnessTargets, ConfigurationIsValidatedWithAReason) {
  StiffnessTargetParams<double> p;
  p.explicit_slope_kPa_per_rad = 12345.0;  // sentinel: a refused configuration must not be written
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
  EXPECT_EQ(p.explicit_slope_kPa_per_rad, 12345.0);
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
    ASSERT_EQ(compute_pressure_targets(pf, static_cast<float>(goal), 90.0f, static_cast<float>(kOffset), &tf), StiffnessTargetStatus::kOk);
    EXPECT_NEAR(static_cast<double>(tf.p_t0_kPa), t.p_t0_kPa, 1e-4);
    EXPECT_NEAR(static_cast<double>(tf.p_t1_kPa), t.p_t1_kPa, 1e-4);
    EXPECT_EQ(tf.clamped(), t.clamped());
  }
}

}  // namespace
}  // namespace softjoint::control
