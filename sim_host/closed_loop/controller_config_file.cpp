#include "controller_config_file.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include "softjoint/joint/firmware_limits.hpp"

namespace softjoint::closed_loop {
namespace {

using joint::ControllerConfig;

enum class Kind { kDouble, kFloat, kInt, kBool, kMpcModel, kDiscretization, kFilterModel };

// One accepted key: where it lives in ControllerConfig. Exactly one accessor matches `kind`.
struct Field {
  const char* key;
  const char* unit;
  bool required;
  Kind kind;
  double& (*d)(ControllerConfig&);
  float& (*f)(ControllerConfig&);
  int& (*i)(ControllerConfig&);
  bool& (*b)(ControllerConfig&);
};

#define SJ_D(KEY, EXPR, UNIT, REQ) \
  Field{KEY, UNIT, REQ, Kind::kDouble, [](ControllerConfig& c) -> double& { return c.EXPR; }, nullptr, nullptr, nullptr}
#define SJ_F(KEY, EXPR, UNIT) \
  Field{KEY, UNIT, false, Kind::kFloat, nullptr, [](ControllerConfig& c) -> float& { return c.EXPR; }, nullptr, nullptr}
#define SJ_I(KEY, EXPR, UNIT) \
  Field{KEY, UNIT, false, Kind::kInt, nullptr, nullptr, [](ControllerConfig& c) -> int& { return c.EXPR; }, nullptr}
#define SJ_B(KEY, EXPR) \
  Field{KEY, "true|false", false, Kind::kBool, nullptr, nullptr, nullptr, [](ControllerConfig& c) -> bool& { return c.EXPR; }}
#define SJ_E(KEY, KIND, UNIT) Field{KEY, UNIT, false, KIND, nullptr, nullptr, nullptr, nullptr}

const std::vector<Field>& fields() {
  static const std::vector<Field> table = {
      // The identified joint model (tools/sysid writes exactly these keys).
      SJ_D("inertia_kg_m2", joint.inertia_kg_m2, "kg m^2", true),
      SJ_D("damping_Nm_s_per_rad", joint.damping_Nm_s_per_rad, "N m s/rad", true),
      SJ_D("stiffness_Nm_per_rad", joint.stiffness_Nm_per_rad, "N m/rad", true),
      SJ_D("alpha1_rad", joint.alpha1_rad, "rad", true),
      SJ_D("alpha2_rad_per_kPa", joint.alpha2_rad_per_kPa, "rad/kPa", true),
      SJ_D("alpha3_rad_per_kPa", joint.alpha3_rad_per_kPa, "rad/kPa", true),
      SJ_D("pressure_pole_per_s", joint.pressure_pole_per_s, "1/s", true),
      SJ_D("pressure_gain_per_s", joint.pressure_gain_per_s, "1/s", true),
      // Timing and model structure.
      SJ_F("inner_period_s", inner_period_s, "s"),
      SJ_I("mpc_period_ticks", mpc_period_ticks, "ticks"),
      SJ_I("sensor_latency_ticks", sensor_latency_ticks, "ticks"),
      SJ_E("mpc_model", Kind::kMpcModel, "equilibrium_plane|paper"),
      SJ_E("discretization", Kind::kDiscretization, "tustin|zoh"),
      SJ_E("filter_model", Kind::kFilterModel, "constant_velocity|paper_torque|equilibrium_plane"),
      SJ_B("offset_free", offset_free),
      SJ_B("unity_pressure_gain", unity_pressure_gain),
      // MPC cost (mpc_types.hpp).
      SJ_D("mpc_weight.angle_per_rad2", mpc_weights.angle_per_rad2, "1/rad^2", false),
      SJ_D("mpc_weight.velocity_per_rad2_s2", mpc_weights.velocity_per_rad2_s2, "s^2/rad^2", false),
      SJ_D("mpc_weight.pressure_per_kPa2", mpc_weights.pressure_per_kPa2, "1/kPa^2", false),
      SJ_D("mpc_weight.input_rate_per_kPa2", mpc_weights.input_rate_per_kPa2, "1/kPa^2", false),
      SJ_D("mpc_weight.terminal_angle_per_rad2", mpc_weights.terminal_angle_per_rad2, "1/rad^2", false),
      SJ_D("mpc_weight.terminal_velocity_per_rad2_s2", mpc_weights.terminal_velocity_per_rad2_s2, "s^2/rad^2", false),
      SJ_D("mpc_weight.terminal_pressure_per_kPa2", mpc_weights.terminal_pressure_per_kPa2, "1/kPa^2", false),
      SJ_D("mpc_weight.angle_violation_per_rad", mpc_weights.angle_violation_per_rad, "1/rad", false),
      // MPC limits.
      SJ_D("mpc_limit.theta_min_rad", mpc_limits.theta_min_rad, "rad", false),
      SJ_D("mpc_limit.theta_max_rad", mpc_limits.theta_max_rad, "rad", false),
      SJ_D("mpc_limit.pressure_min_kPa", mpc_limits.pressure_min_kPa, "kPa", false),
      SJ_D("mpc_limit.pressure_max_kPa", mpc_limits.pressure_max_kPa, "kPa", false),
      SJ_D("mpc_limit.pressure_step_max_kPa", mpc_limits.pressure_step_max_kPa, "kPa per MPC step", false),
      // MPC solver settings.
      SJ_I("mpc.max_iterations", mpc_settings.max_iterations, "iterations"),
      SJ_I("mpc.work_budget", mpc_settings.work_budget, "work units (~ M4F instructions) per solve, <= 0: none"),
      SJ_D("mpc.tolerance", mpc_settings.tolerance, "scaled", false),
      SJ_D("mpc.dependent_pivot", mpc_settings.dependent_pivot, "relative", false),
      SJ_B("mpc.warm_start", mpc_settings.warm_start),
      // Pressure PID (both bladders).
      SJ_F("pid.kp_per_kPa", pid.kp_per_kPa, "1/kPa"),
      SJ_F("pid.ki_per_kPa_s", pid.ki_per_kPa_s, "1/(kPa s)"),
      SJ_F("pid.kd_s_per_kPa", pid.kd_s_per_kPa, "s/kPa"),
      SJ_F("pid.derivative_filter_s", pid.derivative_filter_s, "s"),
      SJ_F("pid.output_min", pid.output_min, "1"),
      SJ_F("pid.output_max", pid.output_max, "1"),
      // Kalman filter (joint_filter.hpp, filter_common.hpp); the model row is filled in by configure().
      SJ_F("filter.gyro_noise_rad_per_s_per_sqrt_Hz", filter.noise.gyro_noise_rad_per_s_per_sqrt_Hz, "rad/s/sqrt(Hz)"),
      SJ_F("filter.gyro_bias_walk_rad_per_s_per_sqrt_s", filter.noise.gyro_bias_walk_rad_per_s_per_sqrt_s,
           "rad/s/sqrt(s)"),
      SJ_F("filter.accel_noise_m_per_s2_per_sqrt_Hz", filter.noise.accel_noise_m_per_s2_per_sqrt_Hz,
           "m/s^2/sqrt(Hz)"),
      SJ_F("filter.gyro_limit_rad_per_s", filter.gates.gyro_limit_rad_per_s, "rad/s"),
      SJ_F("filter.accel_norm_tolerance_m_per_s2", filter.gates.accel_norm_tolerance_m_per_s2, "m/s^2"),
      SJ_F("filter.innovation_gate_chi2", filter.gates.innovation_gate_chi2, "1"),
      SJ_F("filter.max_step_s", filter.gates.max_step_s, "s"),
      SJ_F("filter.gravity_m_per_s2", filter.gates.gravity_m_per_s2, "m/s^2"),
      SJ_F("filter.accel_process_noise_rad_per_s2_per_sqrt_Hz", filter.accel_process_noise_rad_per_s2_per_sqrt_Hz,
           "rad/s^2/sqrt(Hz)"),
      SJ_F("filter.unmodelled_accel_rad_per_s2", filter.unmodelled_accel_rad_per_s2, "rad/s^2"),
      SJ_F("filter.unmodelled_accel_fraction", filter.unmodelled_accel_fraction, "1"),
      SJ_F("filter.centripetal_error_fraction", filter.centripetal_error_fraction, "1"),
      SJ_F("filter.accel_bias_learning_max_rate_rad_per_s", filter.accel_bias_learning_max_rate_rad_per_s, "rad/s"),
      SJ_F("filter.lever_arm_m", filter.lever_arm_m, "m"),
      SJ_F("filter.initial_theta_sigma_rad", filter.initial_theta_sigma_rad, "rad"),
      SJ_F("filter.initial_thetadot_sigma_rad_per_s", filter.initial_thetadot_sigma_rad_per_s, "rad/s"),
      SJ_F("filter.initial_bias_sigma_rad_per_s", filter.initial_bias_sigma_rad_per_s, "rad/s"),
      SJ_F("filter.disturbance_walk_rad_per_sqrt_s", filter.disturbance_walk_rad_per_sqrt_s, "rad/sqrt(s)"),
      SJ_F("filter.initial_disturbance_sigma_rad", filter.initial_disturbance_sigma_rad, "rad"),
      SJ_F("filter.unmodelled_accel_walk_rad_per_s2_per_sqrt_s", filter.unmodelled_accel_walk_rad_per_s2_per_sqrt_s,
           "rad/s^2/sqrt(s)"),
      SJ_F("filter.unmodelled_accel_time_constant_s", filter.unmodelled_accel_time_constant_s, "s"),
      SJ_F("filter.angle_walk_rad_per_sqrt_s", filter.angle_walk_rad_per_sqrt_s, "rad/sqrt(s)"),
      SJ_F("filter.gyro_innovation_gate_chi2", filter.gyro_innovation_gate_chi2, "1"),
      SJ_F("filter.initial_accel_bias_sigma_m_per_s2", filter.initial_accel_bias_sigma_m_per_s2, "m/s^2"),
      SJ_F("filter.accel_bias_walk_m_per_s2_per_sqrt_s", filter.accel_bias_walk_m_per_s2_per_sqrt_s,
           "m/s^2/sqrt(s)"),
      // Stiffness targets (stiffness_targets.hpp).
      SJ_D("stiffness.stiffness_pressure_min_kPa", stiffness_limits.stiffness_pressure_min_kPa, "kPa", false),
      SJ_D("stiffness.stiffness_pressure_max_kPa", stiffness_limits.stiffness_pressure_max_kPa, "kPa", false),
      SJ_D("stiffness.pressure_min_kPa", stiffness_limits.pressure_min_kPa, "kPa", false),
      SJ_D("stiffness.pressure_max_kPa", stiffness_limits.pressure_max_kPa, "kPa", false),
      SJ_B("stiffness.explicit_slope", explicit_stiffness_slope),
      SJ_D("stiffness.slope_kPa_per_rad", stiffness_slope_kPa_per_rad, "kPa/rad", false),
      SJ_D("stiffness_curve.k0_Nm_per_rad", stiffness_curve.k0_Nm_per_rad, "N m/rad", false),
      SJ_D("stiffness_curve.k1_Nm_per_rad_per_kPa", stiffness_curve.k1_Nm_per_rad_per_kPa, "N m/rad/kPa", false),
      SJ_D("stiffness_curve.k2_Nm_per_rad_per_kPa2", stiffness_curve.k2_Nm_per_rad_per_kPa2, "N m/rad/kPa^2", false),
      // Supervisor.
      SJ_F("supervisor.command_timeout_s", supervisor.command_timeout_s, "s"),
      SJ_F("supervisor.max_sensor_age_s", supervisor.max_sensor_age_s, "s"),
      SJ_F("supervisor.over_pressure_kPa", supervisor.over_pressure_kPa, "kPa"),
      // The plant monitor (core/include/softjoint/joint/plant_monitor.hpp).
      SJ_F("monitor.response_command", supervisor.monitor.response_command, "1"),
      SJ_F("monitor.response_settle_s", supervisor.monitor.response_settle_s, "s"),
      SJ_F("monitor.response_window_s", supervisor.monitor.response_window_s, "s"),
      SJ_F("monitor.response_min_change_kPa", supervisor.monitor.response_min_change_kPa, "kPa"),
      SJ_F("monitor.response_vent_floor_kPa", supervisor.monitor.response_vent_floor_kPa, "kPa"),
      SJ_F("monitor.max_still_rate_rad_per_s", supervisor.monitor.max_still_rate_rad_per_s, "rad/s"),
      SJ_F("monitor.leak_window_s", supervisor.monitor.leak_window_s, "s"),
      SJ_F("monitor.leak_command", supervisor.monitor.leak_command, "1"),
      SJ_F("monitor.leak_max_change_kPa", supervisor.monitor.leak_max_change_kPa, "kPa"),
      SJ_F("monitor.leak_still_rate_rad_per_s", supervisor.monitor.leak_still_rate_rad_per_s, "rad/s"),
      SJ_I("monitor.frozen_samples", supervisor.monitor.frozen_samples, "samples"),
      SJ_F("monitor.gyro_full_scale_rad_per_s", supervisor.monitor.gyro_full_scale_rad_per_s, "rad/s"),
      SJ_F("monitor.accel_full_scale_m_per_s2", supervisor.monitor.accel_full_scale_m_per_s2, "m/s^2"),
      SJ_F("monitor.bias_window_s", supervisor.monitor.bias_window_s, "s"),
      SJ_F("monitor.gyro_bias_max_rad_per_s", supervisor.monitor.gyro_bias_max_rad_per_s, "rad/s"),
      SJ_F("monitor.max_still_spread_rad_per_s", supervisor.monitor.max_still_spread_rad_per_s, "rad/s"),
      SJ_F("monitor.accel_norm_tolerance_m_per_s2", supervisor.monitor.accel_norm_tolerance_m_per_s2, "m/s^2"),
  };
  return table;
}

#undef SJ_D
#undef SJ_F
#undef SJ_I
#undef SJ_B
#undef SJ_E

const Field* find_field(const std::string& key) {
  for (const Field& f : fields()) {
    if (key == f.key) return &f;
  }
  return nullptr;
}

struct Name {
  const char* text;
  int value;
};
const Name kMpcModels[] = {{"equilibrium_plane", static_cast<int>(model::ModelStructure::kEquilibriumPlane)},
                           {"paper", static_cast<int>(model::ModelStructure::kPaper)}};
const Name kDiscretizations[] = {{"tustin", static_cast<int>(model::Discretization::kTustin)},
                                 {"zoh", static_cast<int>(model::Discretization::kZeroOrderHold)}};
const Name kFilterModels[] = {{"constant_velocity", static_cast<int>(joint::FilterModel::kConstantVelocity)},
                              {"paper_torque", static_cast<int>(joint::FilterModel::kPaperTorque)},
                              {"equilibrium_plane", static_cast<int>(joint::FilterModel::kEquilibriumPlane)}};

template <std::size_t N>
bool name_to_value(const Name (&names)[N], const std::string& text, int* out) {
  for (const Name& n : names) {
    if (text == n.text) {
      *out = n.value;
      return true;
    }
  }
  return false;
}

template <std::size_t N>
const char* value_to_name(const Name (&names)[N], int value) {
  for (const Name& n : names) {
    if (value == n.value) return n.text;
  }
  return "?";
}

std::string format_double(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

const std::vector<ConfigKey>& controller_config_keys() {
  static const std::vector<ConfigKey> keys = [] {
    std::vector<ConfigKey> out;
    for (const Field& f : fields()) out.push_back(ConfigKey{f.key, f.unit, f.required});
    return out;
  }();
  return keys;
}

bool set_controller_config_value(ControllerConfig* config, const std::string& key, const std::string& value,
                                 std::string* error) {
  const Field* f = find_field(key);
  if (f == nullptr) {
    *error = "unknown key '" + key + "'";
    return false;
  }
  int enum_value = 0;
  switch (f->kind) {
    case Kind::kDouble:
    case Kind::kFloat: {
      double d = 0.0;
      if (!sim::parse_double(value, &d) || !std::isfinite(d)) {
        *error = "'" + key + "' needs a finite number, got '" + value + "'";
        return false;
      }
      if (f->kind == Kind::kDouble) {
        f->d(*config) = d;
        return true;
      }
      // Narrowed only what float holds: beyond its range the cast is undefined (and would be written back as
      // inf), and a value that flushes to zero or to a subnormal would be lost.
      const double magnitude = std::fabs(d);
      if (magnitude > static_cast<double>(std::numeric_limits<float>::max()) ||
          (d != 0.0 && magnitude < static_cast<double>(std::numeric_limits<float>::min()))) {
        *error = "'" + key + "' is a float: " + value + " is outside its range";
        return false;
      }
      f->f(*config) = static_cast<float>(d);
      return true;
    }
    case Kind::kInt: {
      double d = 0.0;
      if (!sim::parse_double(value, &d) || !std::isfinite(d) || d != std::floor(d) || std::fabs(d) > 1e9) {
        *error = "'" + key + "' needs an integer, got '" + value + "'";
        return false;
      }
      f->i(*config) = static_cast<int>(d);
      return true;
    }
    case Kind::kBool:
      if (value == "true" || value == "1") {
        f->b(*config) = true;
      } else if (value == "false" || value == "0") {
        f->b(*config) = false;
      } else {
        *error = "'" + key + "' needs true or false, got '" + value + "'";
        return false;
      }
      return true;
    case Kind::kMpcModel:
      if (!name_to_value(kMpcModels, value, &enum_value)) break;
      config->mpc_model = static_cast<model::ModelStructure>(enum_value);
      return true;
    case Kind::kDiscretization:
      if (!name_to_value(kDiscretizations, value, &enum_value)) break;
      config->discretization = static_cast<model::Discretization>(enum_value);
      return true;
    case Kind::kFilterModel:
      if (!name_to_value(kFilterModels, value, &enum_value)) break;
      config->filter_model = static_cast<joint::FilterModel>(enum_value);
      return true;
  }
  *error = "'" + key + "' must be one of " + f->unit + ", got '" + value + "'";
  return false;
}

bool get_controller_config_value(const ControllerConfig& config, const std::string& key, std::string* value) {
  const Field* f = find_field(key);
  if (f == nullptr) return false;
  // The accessors take a mutable reference; reading through a copy keeps `config` const.
  ControllerConfig c = config;
  switch (f->kind) {
    case Kind::kDouble: *value = format_double(f->d(c)); break;
    case Kind::kFloat: *value = format_double(static_cast<double>(f->f(c))); break;
    case Kind::kInt: *value = std::to_string(f->i(c)); break;
    case Kind::kBool: *value = f->b(c) ? "true" : "false"; break;
    case Kind::kMpcModel: *value = value_to_name(kMpcModels, static_cast<int>(c.mpc_model)); break;
    case Kind::kDiscretization: *value = value_to_name(kDiscretizations, static_cast<int>(c.discretization)); break;
    case Kind::kFilterModel: *value = value_to_name(kFilterModels, static_cast<int>(c.filter_model)); break;
  }
  return true;
}

bool apply_controller_config_entries(const sim::KvMap& entries, const std::string& source, ControllerConfig* config,
                                     std::string* error) {
  for (const auto& [key, entry] : entries) {
    std::string reason;
    if (!set_controller_config_value(config, key, entry.value, &reason)) {
      *error = source + " line " + std::to_string(entry.line) + ": " + reason;
      return false;
    }
  }
  return true;
}

bool load_controller_config_text(const std::string& text, const std::string& source,
                                 const std::vector<std::string>& overrides, ControllerConfig* config,
                                 std::string* error) {
  sim::KvMap entries;
  std::string reason;
  if (!sim::parse_kv_text(text, &entries, &reason)) {
    *error = source + " " + reason;
    return false;
  }
  for (const Field& f : fields()) {
    if (f.required && entries.find(f.key) == entries.end()) {
      *error = source + ": missing required key '" + std::string(f.key) + "'";
      return false;
    }
  }
  ControllerConfig c;
  if (!apply_controller_config_entries(entries, source, &c, error)) return false;
  for (const std::string& o : overrides) {
    std::string key;
    std::string value;
    if (!sim::parse_kv_override(o, &key, &value, &reason) || !set_controller_config_value(&c, key, value, &reason)) {
      *error = "override '" + o + "': " + reason;
      return false;
    }
  }
  *config = c;
  return true;
}

bool load_controller_config(const std::string& path, const std::vector<std::string>& overrides,
                            ControllerConfig* config, std::string* error) {
  std::ifstream file(path);
  if (!file) {
    *error = "cannot open '" + path + "'";
    return false;
  }
  std::stringstream text;
  text << file.rdbuf();
  return load_controller_config_text(text.str(), path, overrides, config, error);
}

std::string format_controller_config(const ControllerConfig& config) {
  std::string out;
  for (const Field& f : fields()) {
    std::string value;
    get_controller_config_value(config, f.key, &value);
    out += std::string(f.key) + " = " + value + "  # " + f.unit + "\n";
  }
  return out;
}

std::string controller_params_path(const std::string& file_name) {
  return std::string(SOFTJOINT_PARAMS_DIR) + "/" + file_name;
}

namespace {

// "KEY = VALUE UNIT is outside (LO, HI] UNIT (the firmware's limit)" when the value breaks the bounds; "" otherwise.
std::string breaks(const char* key, double value, double lo, bool lo_open, double hi, const char* unit) {
  const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) && value <= hi;
  if (ok) return "";
  char text[256];
  std::snprintf(text, sizeof text, "%s = %g %s is outside %c%g, %g] %s (the firmware's compiled limit)", key, value,
                unit, lo_open ? '(' : '[', lo, hi, unit);
  return text;
}

}  // namespace

std::string describe_config_error(const joint::ControllerConfig& c, joint::ConfigError error) {
  using L = joint::FirmwareLimits;
  const double max_p = static_cast<double>(L::kMaxPressure_kPa), max_a = static_cast<double>(L::kMaxAbsAngle_rad);
  std::string why;
  auto first = [&why](const std::string& s) {
    if (why.empty()) why = s;
  };
  if (error == joint::ConfigError::kSupervisor) {
    first(breaks("supervisor.command_timeout_s", static_cast<double>(c.supervisor.command_timeout_s), 0.0, true,
                 static_cast<double>(L::kMaxCommandTimeout_s), "s"));
    first(breaks("supervisor.max_sensor_age_s", static_cast<double>(c.supervisor.max_sensor_age_s), 0.0, true,
                 static_cast<double>(L::kMaxSensorAge_s), "s"));
    first(breaks("supervisor.over_pressure_kPa", static_cast<double>(c.supervisor.over_pressure_kPa), 0.0, true,
                 static_cast<double>(L::kOverPressure_kPa), "kPa"));
    if (why.empty() && joint::validate(c.supervisor.monitor) != joint::PlantMonitorParamsStatus::kOk) {
      why = "a monitor.* threshold is outside its bounds (core/src/joint/plant_monitor.cpp, firmware_limits.hpp)";
    }
  } else if (error == joint::ConfigError::kLimits) {
    first(breaks("mpc_limit.pressure_min_kPa", c.mpc_limits.pressure_min_kPa, 0.0, false, max_p, "kPa"));
    first(breaks("mpc_limit.pressure_max_kPa", c.mpc_limits.pressure_max_kPa, 0.0, false, max_p, "kPa"));
    first(breaks("mpc_limit.theta_min_rad", c.mpc_limits.theta_min_rad, -max_a, false, max_a, "rad"));
    first(breaks("mpc_limit.theta_max_rad", c.mpc_limits.theta_max_rad, -max_a, false, max_a, "rad"));
    first(breaks("stiffness.pressure_min_kPa", c.stiffness_limits.pressure_min_kPa, 0.0, false, max_p, "kPa"));
    first(breaks("stiffness.pressure_max_kPa", c.stiffness_limits.pressure_max_kPa, 0.0, false, max_p, "kPa"));
  }
  const std::string what = joint::to_string(error);
  return why.empty() ? what : what + ": " + why;
}

}  // namespace softjoint::closed_loop
