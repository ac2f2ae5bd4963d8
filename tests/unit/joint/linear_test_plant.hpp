#pragma once
// The joint tests' plant (tests/unit/joint, tests/unit/joint_split).
#include <cmath>
#include <cstdint>

#include "softjoint/joint/joint_controller.hpp"

namespace softjoint::joint::test {

// A small plant that obeys the controller's own model structure: the joint is pulled towards the pressure
// plane's equilibrium angle, the pressures follow the valve commands. Enough to prove the composition; the
// nonlinear simulator tests the controller against real mismatch.
struct LinearTestPlant {
  model::JointParams joint;
  double theta = 0.0, thetadot = 0.0, thetaddot = 0.0, p[2] = {20.0, 20.0};
  double fill_rate_kPa_per_s = 400.0;

  void step(const float u[2], double dt) {
    for (int i = 0; i < 2; ++i) {
      p[i] += fill_rate_kPa_per_s * static_cast<double>(u[i]) * dt;
      if (p[i] < 0.0) p[i] = 0.0;
    }
    const double theta_e = joint.alpha1_rad + joint.alpha2_rad_per_kPa * p[0] + joint.alpha3_rad_per_kPa * p[1];
    thetaddot = (joint.stiffness_Nm_per_rad * (theta_e - theta) - joint.damping_Nm_s_per_rad * thetadot) /
                joint.inertia_kg_m2;
    thetadot += thetaddot * dt;
    theta += thetadot * dt;
  }
  TickInputs sense(uint64_t now_us) const {
    TickInputs in;
    in.now_us = now_us;
    in.pressure_fresh = true;
    in.pressure_kPa[0] = static_cast<float>(p[0]);
    in.pressure_kPa[1] = static_cast<float>(p[1]);
    in.imu_fresh = true;
    const double r = 0.3, g = 9.80665;
    in.imu.gyro_z_rad_per_s = static_cast<float>(thetadot);
    in.imu.accel_x_m_per_s2 = static_cast<float>(-g * std::sin(theta) + r * thetaddot);
    in.imu.accel_y_m_per_s2 = static_cast<float>(g * std::cos(theta) - r * thetadot * thetadot);
    return in;
  }
};

}  // namespace softjoint::joint::test
