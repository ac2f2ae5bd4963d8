#include <gtest/gtest.h>

#include <cmath>

#include "softjoint/estimation/joint_filter.hpp"

namespace softjoint::estimation {
namespace {

// A filter that is confidently wrong refuses every accelerometer sample at its gate; the lock-out recovery
// reopens the covariance so that it comes back.
JointFilterState<double> run_confidently_wrong(std::uint32_t lockout_steps, int steps) {
  JointFilterParams<double> p;
  p.gate_lockout_steps = lockout_steps;
  // A small walk of the unmodelled acceleration a_u. With the default (300 rad/s^2/sqrt(s)) a_u's variance
  // widens the accelerometer's gate so far that the 0.5 rad error is not refused at all: the innovation is
  // booked as a_u, no refusal is counted, the lock-out never fires, and the estimate stays 0.5 rad off for the
  // whole second (measured). This test is about the lock-out, so it uses a filter whose gate can refuse.
  p.unmodelled_accel_walk_rad_per_s2_per_sqrt_s = 1.0;
  JointFilterState<double> s = joint_filter_reset(p, 0.5);  // the joint is really at 0
  s.P = Eigen::Matrix<double, kJointStates, kJointStates>::Identity() * 1e-10;  // ... and sure it is at 0.5
  JointFilterInput<double> in;
  in.imu.gyro_z_rad_per_s = 0.0f;
  in.imu.accel_x_m_per_s2 = 0.0f;
  in.imu.accel_y_m_per_s2 = 9.80665f;
  for (int k = 0; k < steps; ++k) joint_filter_step(s, p, in, 0.001);
  return s;
}

TEST(JointFilterGateLockout, ReopensTheCovarianceAfterARunOfRefusals) {
  const JointFilterState<double> locked = run_confidently_wrong(0, 1000);
  EXPECT_GT(locked.rejected.accel_gated, 990u);
  EXPECT_NEAR(locked.x(kJointTheta), 0.5, 0.05);  // still wrong after a second
  EXPECT_EQ(locked.rejected.gate_lockout_recoveries, 0u);

  const JointFilterState<double> recovered = run_confidently_wrong(200, 1000);
  EXPECT_GE(recovered.rejected.gate_lockout_recoveries, 1u);
  EXPECT_NEAR(recovered.x(kJointTheta), 0.0, 0.02);
  EXPECT_EQ(recovered.consecutive_refusals, 0u);
}

}  // namespace
}  // namespace softjoint::estimation
