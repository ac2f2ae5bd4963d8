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
    Eigen::Matrix<double, 12, 12> inverse = m;
    ASSERT_TRUE(spd_invert_in_place(&inverse));
    const double err = (m * inverse - Eigen::Matrix<double, 12, 12>::Identity()).cwiseAbs().maxCoeff();
    EXPECT_LT(err, trial % 2 == 0 ? 1e-10 : 1e-4) << trial;
    EXPECT_TRUE(inverse.isApprox(inverse.transpose(), 0.0));
  }
}

TEST(SpdInverse, FloatInverseOfAWellConditionedMatrix) {
  std::mt19937 rng(5);
  std::normal_distribution<float> n(0.0f, 1.0f);
  Eigen::Matrix<float, 20, 20> a;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) a(i, j) = n(rng);
  Eigen::Matrix<float, 20, 20> m = a * a.transpose();
  m.diagonal().array() += 5.0f;
  Eigen::Matrix<float, 20, 20> inverse = m;
  ASSERT_TRUE(spd_invert_in_place(&inverse));
  EXPECT_LT((m * inverse - Eigen::Matrix<float, 20, 20>::Identity()).cwiseAbs().maxCoeff(), 1e-4f);
}

TEST(SpdInverse, RefusesIndefiniteAndNonFiniteMatrices) {
  Eigen::Matrix2d m;
  m << 1, 2, 2, 1;  // eigenvalues 3 and -1
  EXPECT_FALSE(spd_invert_in_place(&m));
  m << 1, 0, 0, std::nan("");
  EXPECT_FALSE(spd_invert_in_place(&m));
  m << 4, 0, 0, 0.25;
  ASSERT_TRUE(spd_invert_in_place(&m));
  EXPECT_DOUBLE_EQ(m(0, 0), 0.25);
  EXPECT_DOUBLE_EQ(m(1, 1), 4.0);
  EXPECT_DOUBLE_EQ(m(0, 1), 0.0);
}

}  // namespace
}  // namespace softjoint::control
