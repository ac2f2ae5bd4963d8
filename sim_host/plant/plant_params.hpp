#pragma once
// Every parameter of the reference plant (PLANT.md), in SI units (Pa gauge unless named _abs, m^3, rad, s).
// The values live in ONE file, sim_host/params/plant_nominal.ini; this struct has no nominal defaults on
// purpose, so that the file is the single source of truth. A scenario loads the file and then applies
// "key=value" overrides. Keys in the file are exactly the member names below.

#include <string>
#include <vector>

#include "kv_file.hpp"

namespace softjoint::sim {

struct PlantParams {
  // Integration
  double substep_s = 0.0;                          // fixed RK4 substep; set by the end stop, the spool and Bouc-Wen
  // Air, supply, ambient
  double supply_pressure_Pa = 0.0;                 // gauge
  double atmospheric_pressure_Pa = 0.0;            // absolute
  double gas_constant_J_per_kg_K = 0.0;            // R of air
  double gas_temperature_K = 0.0;                  // T in the polytropic law
  double reference_density_kg_per_m3 = 0.0;        // rho0 of ISO 6358
  double reference_temperature_K = 0.0;            // T0 of ISO 6358
  // Valves (the same valve type on both bladders)
  double spool_natural_frequency_Hz = 0.0;
  double spool_damping_ratio = 0.0;
  double valve_deadband = 0.0;                     // fraction of spool travel
  double valve_conductance_m3_per_s_Pa = 0.0;      // C of ISO 6358, full opening
  double valve_critical_ratio_fill = 0.0;          // b, supply -> bladder
  double valve_critical_ratio_vent = 0.0;          // b, bladder -> exhaust (also the leak)
  double valve_leak_fraction = 0.0;                // C_leak / C, always open to exhaust
  double flow_linear_ratio = 0.0;                  // pressure ratio above which phi falls linearly to 0 at r = 1
  // Bladders
  double polytropic_index = 0.0;                   // n
  double bladder_volume_m3 = 0.0;                  // V_0
  double dead_volume_m3 = 0.0;                     // V_d
  double bladder_compliance_m3_per_Pa = 0.0;       // c_p
  double swept_volume_m3_per_rad = 0.0;            // m (also the moment arm, N m / Pa)
  double arm_factor_0 = 0.0;                       // m_0 = arm_factor_0 * m
  double arm_factor_1 = 0.0;                       // m_1 = arm_factor_1 * m
  double volume_curvature_rad = 0.0;               // theta_m
  double initial_pressure_0_Pa = 0.0;              // gauge
  double initial_pressure_1_Pa = 0.0;              // gauge
  // Joint
  double inertia_kg_m2 = 0.0;
  double damping_Nm_s_per_rad = 0.0;
  double elastic_stiffness_Nm_per_rad = 0.0;       // k_el
  double cubic_stiffness_Nm_per_rad3 = 0.0;        // k_3
  double elastic_offset_rad = 0.0;                 // theta_off
  double link_mass_kg = 0.0;
  double link_com_distance_m = 0.0;                // l_c
  double gravity_m_per_s2 = 0.0;
  double gravity_mount_angle_rad = 0.0;            // theta_mount in -m g l_c sin(theta + theta_mount)
  double joint_limit_min_rad = 0.0;
  double joint_limit_max_rad = 0.0;
  double end_stop_stiffness_Nm_per_rad = 0.0;
  double end_stop_damping_Nm_s_per_rad = 0.0;
  double hysteresis_torque_Nm = 0.0;               // T_h0
  double hysteresis_pressure_coeff_Nm_per_Pa = 0.0;  // c_h
  double hysteresis_yield_angle_rad = 0.0;         // theta_y
  double initial_angle_rad = 0.0;
  // Sensors
  double sensor_period_s = 0.0;                    // pressure and IMU sampling period
  double pressure_noise_sd_Pa = 0.0;
  double pressure_offset_sd_Pa = 0.0;              // drawn once per sensor from the seed
  double pressure_delay_s = 0.0;
  double pressure_adc_bits = 0.0;
  double pressure_range_min_Pa = 0.0;              // gauge pressure at ADC code 0
  double pressure_range_max_Pa = 0.0;              // gauge pressure at the top code
  double imu_radius_m = 0.0;                       // r
  double imu_delay_s = 0.0;
  double gyro_noise_density_rad_per_s_sqrtHz = 0.0;
  double gyro_bias_sd_rad_per_s = 0.0;             // initial bias, drawn from the seed
  double gyro_bias_walk_rad_per_s_sqrt_s = 0.0;    // random walk of the bias
  double gyro_lsb_rad_per_s = 0.0;
  double gyro_range_rad_per_s = 0.0;
  double accel_noise_density_m_per_s2_sqrtHz = 0.0;
  double accel_bias_sd_m_per_s2 = 0.0;             // per axis, drawn from the seed
  double accel_lsb_m_per_s2 = 0.0;
  double accel_range_m_per_s2 = 0.0;
};

struct ParamField {
  const char* key;
  const char* unit;
  double PlantParams::*member;
};

// The table of every field: its key in the file, its unit and where it goes.
const std::vector<ParamField>& plant_param_fields();

// Sets one field by key. False (with a reason) for an unknown key or a non-numeric value.
bool set_plant_param(PlantParams* params, const std::string& key, const std::string& value, std::string* error);

// Loads a complete parameter file: every field must be present exactly once and no unknown key may appear.
bool load_plant_params(const std::string& path, PlantParams* out, std::string* error);

// Applies "key=value" overrides on top of loaded parameters (e.g. a scenario's).
bool apply_plant_overrides(const std::vector<std::string>& overrides, PlantParams* params, std::string* error);

// Physical sanity (positive volumes, ratios in (0,1), limits ordered, finite values ...). False with a reason.
bool validate_plant_params(const PlantParams& params, std::string* error);

// The nominal file that ships with the source tree (absolute path fixed at configure time).
std::string nominal_plant_params_path();

}  // namespace softjoint::sim
