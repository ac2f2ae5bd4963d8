// The bridge from the 4-state joint model to the joint filter's model terms.
#include "softjoint/estimation/model_coupling.hpp"

#include <gtest/gtest.h>

namespace softjoint::estimation {
namespace {

TEST(ModelCoupling, ReadsTheThetaddotRowOfTheModel) {
  model::JointParams jp;  // I = 0.04, K_d = 1, K_s = 20, alpha_2 = 0.015, alpha_3 = -0.015
  const model::ContinuousModel m = model::continuous_model(jp);
  const auto row = accel_row_from_model<double>(m);
  // Eq. 7: thetaddot = (-K_d thetadot + K_s (alpha_2 (P_D0 - P_0) + alpha_3 (P_D1 - P_1))) / I
  EXPECT_DOUBLE_EQ(row.from_theta_per_s2, 0.0);
  EXPECT_DOUBLE_EQ(row.from_thetadot_per_s, -1.0 / 0.04);
  EXPECT_DOUBLE_EQ(row.from_p0_rad_per_s2_per_kPa, -20.0 * 0.015 / 0.04);
  EXPECT_DOUBLE_EQ(row.from_p1_rad_per_s2_per_kPa, 20.0 * 0.015 / 0.04);
  EXPECT_DOUBLE_EQ(row.from_pd0_rad_per_s2_per_kPa, 20.0 * 0.015 / 0.04);
  EXPECT_DOUBLE_EQ(row.from_pd1_rad_per_s2_per_kPa, -20.0 * 0.015 / 0.04);
  // Eq. 7 has no restoring term, so an equilibrium-angle offset does not enter it.
  EXPECT_DOUBLE_EQ(row.from_disturbance_per_s2, 0.0);
  // The equilibrium plane: (K_s (alpha_1 + alpha_2 P_0 + alpha_3 P_1 + d - theta) - K_d thetadot) / I, so d
  // enters with K_s / I = 500 1/s^2, the opposite of theta's coefficient.
  const auto plane = accel_row_from_model<double>(model::continuous_model(jp, model::ModelStructure::kEquilibriumPlane));
  EXPECT_DOUBLE_EQ(plane.from_theta_per_s2, -20.0 / 0.04);
  EXPECT_DOUBLE_EQ(plane.from_disturbance_per_s2, 20.0 / 0.04);
  EXPECT_DOUBLE_EQ(plane.from_p0_rad_per_s2_per_kPa, 20.0 * 0.015 / 0.04);
  // P_D0 - P_0 = 10 kPa on bladder 0, nothing on bladder 1: 20 * 0.015 * 10 / 0.04 = 75 rad/s^2.
  EXPECT_DOUBLE_EQ(row.drive_rad_per_s2(50.0, 30.0, 60.0, 30.0), 75.0);
  const auto rowf = accel_row_from_model<float>(m);
  EXPECT_FLOAT_EQ(rowf.drive_rad_per_s2(50.0f, 30.0f, 60.0f, 30.0f), 75.0f);
}

TEST(ModelCoupling, AppliedRowMakesTheFilterPredictTheModel) {
  const model::ContinuousModel m = model::continuous_model(model::JointParams{});
  const auto row = accel_row_from_model<double>(m);
  JointFilterParams<double> p;
  p.accel_from_theta_per_s2 = 123.0;  // overwritten
  p.accel_from_disturbance_per_s2 = 7.0;  // overwritten (Eq. 7: zero)
  apply_accel_row(row, &p);
  EXPECT_DOUBLE_EQ(p.accel_from_theta_per_s2, 0.0);
  EXPECT_DOUBLE_EQ(p.accel_from_thetadot_per_s, -25.0);
  EXPECT_DOUBLE_EQ(p.accel_from_disturbance_per_s2, row.from_disturbance_per_s2);
  // rho = 25 1/s: the default 20 ms step is at the limit of 0.5 and still accepted.
  EXPECT_EQ(validate(p), FilterParamsStatus::kOk);
  // The filter's prediction of thetadot over a short step follows the model: thetadot' = -25 thetadot +
  // drive.
  auto s = joint_filter_reset(p, 0.0, 1.0);
  const double drive = row.drive_rad_per_s2(0.0, 0.0, 10.0, 0.0);
  ASSERT_TRUE(joint_filter_predict(s, p, drive, 0.001));
  EXPECT_NEAR(s.x(kJointThetaDot), 1.0 + 0.001 * (-25.0 * 1.0 + drive), 0.001 * 0.001 * 25.0 * 60.0);
}

}  // namespace
}  // namespace softjoint::estimation
