#include "softjoint/estimation/sin_cos.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace softjoint::estimation {
namespace {

TEST(SinCos, FloatWithinOneUnitInTheLastPlaceOverTheWholeRange) {
  double worst_sin = 0.0, worst_cos = 0.0;
  for (int i = -2000000; i <= 2000000; ++i) {
    const float x = static_cast<float>(i) * 0.0029f;  // +-5800 rad, every quadrant many times
    const SinCos sc = sin_cos(x);
    worst_sin = std::fmax(worst_sin, std::fabs(static_cast<double>(sc.sin) - std::sin(static_cast<double>(x))));
    worst_cos = std::fmax(worst_cos, std::fabs(static_cast<double>(sc.cos) - std::cos(static_cast<double>(x))));
  }
  EXPECT_LT(worst_sin, 1.5e-7);  // measured 1.14e-7 (one float ulp at 1 is 1.19e-7)
  EXPECT_LT(worst_cos, 1.5e-7);
}

TEST(SinCos, QuadrantsAndExactPoints) {
  const float pi = 3.14159265f;
  EXPECT_EQ(sin_cos(0.0f).sin, 0.0f);
  EXPECT_EQ(sin_cos(0.0f).cos, 1.0f);
  EXPECT_NEAR(sin_cos(pi / 2).sin, 1.0f, 1e-7f);
  EXPECT_NEAR(sin_cos(pi / 2).cos, 0.0f, 1e-7f);
  EXPECT_NEAR(sin_cos(pi).cos, -1.0f, 1e-7f);
  EXPECT_NEAR(sin_cos(-pi / 2).sin, -1.0f, 1e-7f);
  EXPECT_NEAR(sin_cos(3 * pi / 4).sin, std::sqrt(0.5f), 2e-7f);
  EXPECT_NEAR(sin_cos(3 * pi / 4).cos, -std::sqrt(0.5f), 2e-7f);
  EXPECT_NEAR(sin_cos(-3 * pi / 4).sin, -std::sqrt(0.5f), 2e-7f);
  EXPECT_NEAR(sin_cos(-3 * pi / 4).cos, -std::sqrt(0.5f), 2e-7f);
}

TEST(SinCos, HugeAnglesAndNanAreNan) {
  EXPECT_TRUE(std::isnan(sin_cos(6000.0f).sin));
  EXPECT_TRUE(std::isnan(sin_cos(-1e30f).cos));
  EXPECT_TRUE(std::isnan(sin_cos(std::numeric_limits<float>::infinity()).sin));
  EXPECT_TRUE(std::isnan(sin_cos(std::nanf("")).cos));
  EXPECT_FALSE(std::isnan(sin_cos(5999.0f).sin));
}

TEST(SinCos, DoubleIsTheLibrary) {
  for (double x : {-3.0, -0.5, 0.0, 0.7, 2.5, 100.0}) {
    EXPECT_EQ(sin_cos(x).sin, std::sin(x));
    EXPECT_EQ(sin_cos(x).cos, std::cos(x));
  }
}

}  // namespace
}  // namespace softjoint::estimation
