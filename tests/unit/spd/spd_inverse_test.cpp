#include "softjoint/control/spd_inverse.hpp"

#include <gtest/gtest.h>

#include <random>

namespace softjoint::control {
namespace {

TEST(SpdInverse, InvertsRandomWellAndPoorlyConditionedMatrices) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Matrix<double, 12, 12> a;
    for (int i = 0; i < 12; ++i)
      for (int j = 0; j < 12; ++j) a(i, j) = n(rng);
    Eigen::Matrix<double, 12, 12> m = a * a.transpose();
    m.diagonal().array() += (trial % 2 == 0) ? 1.0 : 1e-6;  // condition numbers ~1e2 and ~1e8
    Eigen::Matrix<double, 12, 12> inverse;
    ASSERT_TRUE(spd_inverse<12>(m, &inverse));
    const double err = (m * inverse - Eigen::Matrix<double, 12, 12>::Identity()).cwiseAbs().maxCoeff();
    EXPECT_LT(err, trial % 2 == 0 ? 1e-10 : 1e-4) << trial;
    EXPECT_TRUE(inverse.isApprox(inverse.transpose(), 0.0));
  }
}

TEST(SpdInverse, RefusesIndefiniteAndNonFiniteMatrices) {
  Eigen::Matrix2d m;
  m << 1, 2, 2, 1;  // eigenvalues 3 and -1
  Eigen::Matrix2d out = Eigen::Matrix2d::Constant(7.0);
  EXPECT_FALSE(spd_inverse<2>(m, &out));
  EXPECT_EQ(out(0, 0), 7.0);  // untouched
  m << 1, 0, 0, std::nan("");
  EXPECT_FALSE(spd_inverse<2>(m, &out));
  m << 4, 0, 0, 0.25;
  ASSERT_TRUE(spd_inverse<2>(m, &out));
  EXPECT_DOUBLE_EQ(out(0, 0), 0.25);
  EXPECT_DOUBLE_EQ(out(1, 1), 4.0);
}

}  // namespace
}  // namespace softjoint::control
