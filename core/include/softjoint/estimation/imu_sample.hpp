#pragma once
// One IMU sample as the controller sees it, and the axis convention shared by the plant simulator and the filter.
//
// The IMU sits on the upper link at radius r from the joint; the link moves in a vertical plane and theta = 0 is
// the link pointing straight up. Sensor axes, fixed to the link:
//   x: tangential, pointing in the direction of increasing theta
//   y: along the link, pointing away from the joint
//   z: the joint axis; the gyro reads thetadot about it
// Specific force (what an accelerometer measures), with g = 9.80665 m/s^2:
//   f_x = -g sin(theta) + r thetaddot      (+ bias + noise)
//   f_y = +g cos(theta) - r thetadot^2     (+ bias + noise)
// so at rest theta = atan2(-f_x, f_y).

#include <cmath>

namespace softjoint::estimation {

inline constexpr float kGravity_m_per_s2 = 9.80665f;

struct ImuSample {
  float gyro_z_rad_per_s = 0.0f;   // joint rate about the joint axis
  float accel_x_m_per_s2 = 0.0f;   // tangential specific force
  float accel_y_m_per_s2 = 0.0f;   // radial specific force (along the link, outward)
};

// The joint angle implied by the accelerometer alone, valid when the link does not accelerate.
template <typename Scalar>
Scalar accel_angle_rad(Scalar accel_x_m_per_s2, Scalar accel_y_m_per_s2) {
  return std::atan2(-accel_x_m_per_s2, accel_y_m_per_s2);
}

}  // namespace softjoint::estimation
