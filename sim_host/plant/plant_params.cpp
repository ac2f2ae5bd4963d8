#include "plant_params.hpp"

#include <cmath>

#ifndef SOFTJOINT_PARAMS_DIR
#error "SOFTJOINT_PARAMS_DIR must point at sim_host/params"
#endif

namespace softjoint::sim {

#define SJ_FIELD(name, unit) ParamField{#name, unit, &PlantParams::name}

const std::vector<ParamField>& plant_param_fields() {
  static const std::vector<ParamField> fields = {
      SJ_FIELD(substep_s, "s"),
      SJ_FIELD(supply_pressure_Pa, "Pa gauge"),
      SJ_FIELD(atmospheric_pressure_Pa, "Pa abs"),
      SJ_FIELD(gas_constant_J_per_kg_K, "J/(kg K)"),
      SJ_FIELD(gas_temperature_K, "K"),
      SJ_FIELD(reference_density_kg_per_m3, "kg/m^3"),
      SJ_FIELD(reference_temperature_K, "K"),
      SJ_FIELD(spool_natural_frequency_Hz, "Hz"),
      SJ_FIELD(spool_damping_ratio, "1"),
      SJ_FIELD(valve_deadband, "1 (spool travel)"),
      SJ_FIELD(valve_conductance_m3_per_s_Pa, "m^3/(s Pa)"),
      SJ_FIELD(valve_critical_ratio_fill, "1"),
      SJ_FIELD(valve_critical_ratio_vent, "1"),
      SJ_FIELD(valve_leak_fraction, "1 (of C)"),
      SJ_FIELD(flow_linear_ratio, "1"),
      SJ_FIELD(polytropic_index, "1"),
      SJ_FIELD(bladder_volume_m3, "m^3"),
      SJ_FIELD(dead_volume_m3, "m^3"),
      SJ_FIELD(bladder_compliance_m3_per_Pa, "m^3/Pa"),
      SJ_FIELD(swept_volume_m3_per_rad, "m^3/rad"),
      SJ_FIELD(arm_factor_0, "1"),
      SJ_FIELD(arm_factor_1, "1"),
      SJ_FIELD(volume_curvature_rad, "rad"),
      SJ_FIELD(initial_pressure_0_Pa, "Pa gauge"),
      SJ_FIELD(initial_pressure_1_Pa, "Pa gauge"),
      SJ_FIELD(inertia_kg_m2, "kg m^2"),
      SJ_FIELD(damping_Nm_s_per_rad, "N m s/rad"),
      SJ_FIELD(elastic_stiffness_Nm_per_rad, "N m/rad"),
      SJ_FIELD(cubic_stiffness_Nm_per_rad3, "N m/rad^3"),
      SJ_FIELD(elastic_offset_rad, "rad"),
      SJ_FIELD(link_mass_kg, "kg"),
      SJ_FIELD(link_com_distance_m, "m"),
      SJ_FIELD(gravity_m_per_s2, "m/s^2"),
      SJ_FIELD(gravity_mount_angle_rad, "rad"),
      SJ_FIELD(joint_limit_min_rad, "rad"),
      SJ_FIELD(joint_limit_max_rad, "rad"),
      SJ_FIELD(end_stop_stiffness_Nm_per_rad, "N m/rad"),
      SJ_FIELD(end_stop_damping_Nm_s_per_rad, "N m s/rad"),
      SJ_FIELD(hysteresis_torque_Nm, "N m"),
      SJ_FIELD(hysteresis_pressure_coeff_Nm_per_Pa, "N m/Pa"),
      SJ_FIELD(hysteresis_yield_angle_rad, "rad"),
      SJ_FIELD(initial_angle_rad, "rad"),
      SJ_FIELD(sensor_period_s, "s"),
      SJ_FIELD(pressure_noise_sd_Pa, "Pa"),
      SJ_FIELD(pressure_offset_sd_Pa, "Pa"),
      SJ_FIELD(pressure_delay_s, "s"),
      SJ_FIELD(pressure_adc_bits, "bit"),
      SJ_FIELD(pressure_range_min_Pa, "Pa gauge"),
      SJ_FIELD(pressure_range_max_Pa, "Pa gauge"),
      SJ_FIELD(imu_radius_m, "m"),
      SJ_FIELD(imu_delay_s, "s"),
      SJ_FIELD(gyro_noise_density_rad_per_s_sqrtHz, "rad/s/sqrt(Hz)"),
      SJ_FIELD(gyro_bias_sd_rad_per_s, "rad/s"),
      SJ_FIELD(gyro_bias_walk_rad_per_s_sqrt_s, "rad/s/sqrt(s)"),
      SJ_FIELD(gyro_lsb_rad_per_s, "rad/s"),
      SJ_FIELD(gyro_range_rad_per_s, "rad/s"),
      SJ_FIELD(accel_noise_density_m_per_s2_sqrtHz, "m/s^2/sqrt(Hz)"),
      SJ_FIELD(accel_bias_sd_m_per_s2, "m/s^2"),
      SJ_FIELD(accel_lsb_m_per_s2, "m/s^2"),
      SJ_FIELD(accel_range_m_per_s2, "m/s^2"),
  };
  return fields;
}

#undef SJ_FIELD

bool set_plant_param(PlantParams* params, const std::string& key, const std::string& value, std::string* error) {
  for (const ParamField& f : plant_param_fields()) {
    if (key == f.key) {
      double v = 0.0;
      if (!parse_double(value, &v)) {
        *error = "key '" + key + "': '" + value + "' is not a number";
        return false;
      }
      params->*(f.member) = v;
      return true;
    }
  }
  *error = "unknown plant parameter '" + key + "'";
  return false;
}

bool load_plant_params(const std::string& path, PlantParams* out, std::string* error) {
  KvMap map;
  if (!parse_kv_file(path, &map, error)) return false;
  PlantParams p;
  for (const auto& [key, entry] : map) {
    if (!set_plant_param(&p, key, entry.value, error)) {
      *error = path + ":" + std::to_string(entry.line) + ": " + *error;
      return false;
    }
  }
  for (const ParamField& f : plant_param_fields()) {
    if (map.count(f.key) == 0) {
      *error = path + ": missing plant parameter '" + std::string(f.key) + "' (" + f.unit + ")";
      return false;
    }
  }
  *out = p;
  return true;
}

bool apply_plant_overrides(const std::vector<std::string>& overrides, PlantParams* params, std::string* error) {
  PlantParams p = *params;
  for (const std::string& o : overrides) {
    std::string key;
    std::string value;
    if (!parse_kv_override(o, &key, &value, error)) return false;
    if (!set_plant_param(&p, key, value, error)) return false;
  }
  *params = p;
  return true;
}

bool validate_plant_params(const PlantParams& p, std::string* error) {
  for (const ParamField& f : plant_param_fields()) {
    if (!std::isfinite(p.*(f.member))) {
      *error = std::string(f.key) + " is not finite";
      return false;
    }
  }
  struct Check {
    bool ok;
    const char* reason;
  };
  const Check checks[] = {
      {p.substep_s > 0.0 && p.substep_s <= 1e-3, "substep_s must be in (0, 1e-3] s"},
      {p.sensor_period_s >= p.substep_s, "sensor_period_s must be >= substep_s"},
      {p.atmospheric_pressure_Pa > 0.0, "atmospheric_pressure_Pa must be > 0"},
      {p.supply_pressure_Pa > 0.0, "supply_pressure_Pa must be > 0 (gauge)"},
      {p.gas_constant_J_per_kg_K > 0.0 && p.gas_temperature_K > 0.0, "R and T must be > 0"},
      {p.reference_density_kg_per_m3 > 0.0 && p.reference_temperature_K > 0.0, "rho0 and T0 must be > 0"},
      {p.spool_natural_frequency_Hz > 0.0 && p.spool_damping_ratio > 0.0, "spool frequency and damping must be > 0"},
      {p.valve_deadband >= 0.0 && p.valve_deadband < 1.0, "valve_deadband must be in [0, 1)"},
      {p.valve_conductance_m3_per_s_Pa >= 0.0 && p.valve_leak_fraction >= 0.0, "conductances must be >= 0"},
      {p.valve_critical_ratio_fill > 0.0 && p.valve_critical_ratio_fill < 1.0, "fill critical ratio in (0, 1)"},
      {p.valve_critical_ratio_vent > 0.0 && p.valve_critical_ratio_vent < 1.0, "vent critical ratio in (0, 1)"},
      {p.flow_linear_ratio > p.valve_critical_ratio_fill && p.flow_linear_ratio > p.valve_critical_ratio_vent &&
           p.flow_linear_ratio < 1.0,
       "flow_linear_ratio must lie above both critical ratios and below 1"},
      {p.polytropic_index >= 1.0 && p.polytropic_index <= 1.4, "polytropic_index must be in [1, 1.4]"},
      {p.bladder_volume_m3 > 0.0 && p.dead_volume_m3 >= 0.0, "volumes must be > 0"},
      {p.bladder_compliance_m3_per_Pa >= 0.0, "compliance must be >= 0"},
      {p.swept_volume_m3_per_rad > 0.0 && p.arm_factor_0 > 0.0 && p.arm_factor_1 > 0.0, "arms must be > 0"},
      {p.volume_curvature_rad > 0.0, "volume_curvature_rad must be > 0"},
      {p.inertia_kg_m2 > 0.0 && p.damping_Nm_s_per_rad >= 0.0, "I > 0 and K_d >= 0"},
      {p.elastic_stiffness_Nm_per_rad >= 0.0 && p.cubic_stiffness_Nm_per_rad3 >= 0.0, "k_el, k_3 >= 0"},
      {p.joint_limit_min_rad < p.joint_limit_max_rad, "joint_limit_min_rad must be < joint_limit_max_rad"},
      {p.end_stop_stiffness_Nm_per_rad > 0.0 && p.end_stop_damping_Nm_s_per_rad >= 0.0, "end stop K > 0, D >= 0"},
      {p.hysteresis_torque_Nm >= 0.0 && p.hysteresis_pressure_coeff_Nm_per_Pa >= 0.0, "hysteresis torque >= 0"},
      {p.hysteresis_yield_angle_rad > 0.0, "hysteresis_yield_angle_rad must be > 0"},
      {p.pressure_adc_bits >= 1.0 && p.pressure_adc_bits <= 24.0, "pressure_adc_bits in [1, 24]"},
      {p.pressure_range_min_Pa < p.pressure_range_max_Pa, "pressure range must be ordered"},
      {p.pressure_delay_s >= 0.0 && p.imu_delay_s >= 0.0, "delays must be >= 0"},
      {p.imu_radius_m >= 0.0, "imu_radius_m must be >= 0"},
      {p.gyro_lsb_rad_per_s > 0.0 && p.gyro_range_rad_per_s > 0.0, "gyro lsb and range > 0"},
      {p.accel_lsb_m_per_s2 > 0.0 && p.accel_range_m_per_s2 > 0.0, "accel lsb and range > 0"},
      {p.pressure_noise_sd_Pa >= 0.0 && p.pressure_offset_sd_Pa >= 0.0 && p.gyro_noise_density_rad_per_s_sqrtHz >= 0.0 &&
           p.gyro_bias_sd_rad_per_s >= 0.0 && p.gyro_bias_walk_rad_per_s_sqrt_s >= 0.0 &&
           p.accel_noise_density_m_per_s2_sqrtHz >= 0.0 && p.accel_bias_sd_m_per_s2 >= 0.0,
       "noise levels must be >= 0"},
  };
  for (const Check& c : checks) {
    if (!c.ok) {
      *error = c.reason;
      return false;
    }
  }
  return true;
}

std::string nominal_plant_params_path() { return std::string(SOFTJOINT_PARAMS_DIR) + "/plant_nominal.ini"; }

}  // namespace softjoint::sim
