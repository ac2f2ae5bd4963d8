#include "plant_checks.hpp"

#include <cmath>
#include <vector>

#include "plant.hpp"

namespace softjoint::sim {

double settled_angle_rad(const PlantParams& p, double p0, double p1, double start_torque_Nm) {
  Plant plant(p, 1);
  plant.set_ideal_pressure(0, p0);
  plant.set_ideal_pressure(1, p1);
  plant.set_external_torque_Nm(start_torque_Nm);
  plant.advance(1.0);
  for (int k = 0; k < 2000; ++k) {
    plant.set_external_torque_Nm(start_torque_Nm * (1.0 - (k + 1) / 2000.0));
    plant.advance(1e-3);
  }
  plant.advance(1.0);
  return plant.truth().theta_rad;
}

double static_equilibrium_rad(const PlantParams& p, double p0, double p1, double z) {
  const Plant plant(p, 0);  // only for its torque helper
  auto balance = [&](double th) {
    const double e = th - p.elastic_offset_rad;
    const double hysteresis = (p.hysteresis_torque_Nm + p.hysteresis_pressure_coeff_Nm_per_Pa * (p0 + p1)) * z;
    return plant.pneumatic_torque_Nm(th, p0, p1) - p.elastic_stiffness_Nm_per_rad * e -
           p.cubic_stiffness_Nm_per_rad3 * e * e * e - hysteresis -
           p.link_mass_kg * p.gravity_m_per_s2 * p.link_com_distance_m * std::sin(th + p.gravity_mount_angle_rad);
  };
  double lo = p.joint_limit_min_rad, hi = p.joint_limit_max_rad;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (balance(mid) > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double ringing_frequency_Hz(const PlantParams& p, double pressure_Pa, double torque_Nm) {
  Plant plant(p, 1);
  plant.set_ideal_pressure(0, pressure_Pa);
  plant.set_ideal_pressure(1, pressure_Pa);
  plant.set_external_torque_Nm(torque_Nm);
  plant.advance(2.0);
  plant.set_external_torque_Nm(0.0);
  std::vector<double> theta;
  for (int k = 0; k < 3000; ++k) {
    plant.advance(1e-3);
    theta.push_back(plant.truth().theta_rad);
  }
  const double final_theta = theta.back();
  std::vector<double> crossings;
  for (size_t k = 1; k < theta.size(); ++k) {
    if ((theta[k - 1] - final_theta) * (theta[k] - final_theta) < 0.0) {
      crossings.push_back(static_cast<double>(k) * 1e-3);
    }
  }
  if (crossings.size() < 3) return 0.0;
  return 1.0 / (crossings[2] - crossings[0]);
}

double static_stiffness_Nm_per_rad(const PlantParams& p, double pressure_Pa, double torque_Nm) {
  auto angle_at = [&](double torque) {
    Plant plant(p, 1);
    plant.set_ideal_pressure(0, pressure_Pa);
    plant.set_ideal_pressure(1, pressure_Pa);
    plant.set_external_torque_Nm(torque);
    plant.advance(4.0);
    return plant.truth().theta_rad;
  };
  return 2.0 * torque_Nm / (angle_at(torque_Nm) - angle_at(-torque_Nm));
}

double hysteresis_loop_width_rad(const PlantParams& p, double pressure_Pa, double torque_Nm, double period_s) {
  Plant plant(p, 1);
  plant.set_ideal_pressure(0, pressure_Pa);
  plant.set_ideal_pressure(1, pressure_Pa);
  double descending = std::nan(""), ascending = std::nan("");
  double prev = 0.0;
  const long steps = std::lround(1.125 * period_s / 1e-3);  // one full loop, then the next ascending crossing
  for (long k = 1; k <= steps; ++k) {
    const double torque = torque_Nm * std::sin(2.0 * M_PI * static_cast<double>(k) * 1e-3 / period_s);
    plant.set_external_torque_Nm(torque);
    plant.advance(1e-3);
    if (prev > 0.0 && torque <= 0.0) descending = plant.truth().theta_rad;
    if (prev < 0.0 && torque >= 0.0) ascending = plant.truth().theta_rad;
    prev = torque;
  }
  return descending - ascending;
}

}  // namespace softjoint::sim
