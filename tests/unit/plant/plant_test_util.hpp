#pragma once
// Shared helpers for the plant tests: the nominal parameters (with overrides) and unit conversions.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "plant.hpp"

namespace softjoint::sim::test {

inline constexpr double kPsi_Pa = 6894.757;
inline constexpr double kDeg = 3.14159265358979323846 / 180.0;

// The nominal parameter file with `overrides` applied; fails the calling test if anything is wrong.
inline PlantParams nominal(const std::vector<std::string>& overrides = {}) {
  PlantParams p;
  std::string error;
  EXPECT_TRUE(load_plant_params(nominal_plant_params_path(), &p, &error)) << error;
  EXPECT_TRUE(apply_plant_overrides(overrides, &p, &error)) << error;
  EXPECT_TRUE(validate_plant_params(p, &error)) << error;
  return p;
}

// Sensors without any random or fixed error, for tests of the deterministic part of the sensor model.
inline std::vector<std::string> ideal_sensors() {
  return {"pressure_noise_sd_Pa=0",     "pressure_offset_sd_Pa=0",  "gyro_noise_density_rad_per_s_sqrtHz=0",
          "gyro_bias_sd_rad_per_s=0",   "gyro_bias_walk_rad_per_s_sqrt_s=0", "accel_noise_density_m_per_s2_sqrtHz=0",
          "accel_bias_sd_m_per_s2=0"};
}

inline std::vector<std::string> no_hysteresis() {
  return {"hysteresis_torque_Nm=0", "hysteresis_pressure_coeff_Nm_per_Pa=0"};
}

inline std::vector<std::string> join(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

}  // namespace softjoint::sim::test
