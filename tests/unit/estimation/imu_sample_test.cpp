#include "softjoint/estimation/imu_sample.hpp"

#include <gtest/gtest.h>

namespace softjoint::estimation {
namespace {

TEST(ImuConvention, AccelAngleRecoversThetaAtRest) {
  for (double theta : {-1.3, -0.5, 0.0, 0.2, 1.0, 1.39}) {
    const double fx = -9.80665 * std::sin(theta);
    const double fy = 9.80665 * std::cos(theta);
    EXPECT_NEAR(accel_angle_rad(fx, fy), theta, 1e-12);
  }
  // Tilting towards positive theta makes the tangential reading negative.
  EXPECT_GT(accel_angle_rad(-1.0f, 9.8f), 0.0f);
}

}  // namespace
}  // namespace softjoint::estimation
