#include "controller_config_file.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include "softjoint/joint/firmware_limits.hpp"

namespace softjoint::closed_loop {
namespace {

using joint::ControllerConfig;
using joint::FieldKind;
using joint::ParameterDef;

// The parameters a controller file may hold: the table's, except the node's own (node id, telemetry rate, build).
bool in_files(const ParameterDef& p) { return p.kind != FieldKind::kNode && !p.read_only; }

const ParameterDef* find_file_parameter(const std::string& key) {
  const ParameterDef* p = joint::find_parameter(key.c_str());
  return p != nullptr && in_files(*p) ? p : nullptr;
}

std::string range_text(const ParameterDef& p) {
  std::string text = "[" + format_number(p.min, false) + ", " + format_number(p.max, false) + "]";
  if (p.unit[0] != '\0') text += std::string(" ") + p.unit;
  return text;
}

std::string enum_choices(const ParameterDef& p) {
  std::string out;
  for (uint8_t i = 0; i < p.enum_count; ++i) out += (i == 0 ? "" : "|") + std::string(p.enum_names[i]);
  return out;
}

std::string unit_column(const ParameterDef& p) {
  if (p.kind == FieldKind::kBool) return "true|false";
  if (p.kind == FieldKind::kEnum) return enum_choices(p);
  return p.unit;
}

// A number followed by letters ("1.3 rad", "75deg"): the unit belongs in the key, not the value.
bool is_number_with_unit(const std::string& text) {
  const char* begin = text.c_str();
  char* end = nullptr;
  std::strtod(begin, &end);
  if (end == begin) return false;
  while (*end == ' ' || *end == '\t') ++end;
  return std::isalpha(static_cast<unsigned char>(*end)) != 0;
}

// The value `text` for parameter `p` as the table stores it (enumerations by index). False with a reason.
bool parse_value(const ParameterDef& p, const std::string& text, double* out, std::string* error) {
  const std::string key = p.name;
  if (p.kind == FieldKind::kBool) {
    if (text == "true" || text == "1") {
      *out = 1.0;
    } else if (text == "false" || text == "0") {
      *out = 0.0;
    } else {
      *error = "'" + key + "' needs true or false, got '" + text + "'";
      return false;
    }
    return true;
  }
  if (p.kind == FieldKind::kEnum) {
    for (uint8_t i = 0; i < p.enum_count; ++i) {
      if (text == p.enum_names[i]) {
        *out = i;
        return true;
      }
    }
    *error = "'" + key + "' must be one of " + enum_choices(p) + ", got '" + text + "'";
    return false;
  }
  double d = 0.0;
  if (!sim::parse_double(text, &d) || !std::isfinite(d)) {
    if (is_number_with_unit(text)) {
      *error = "'" + key + "' takes a plain number in " + (p.unit[0] != '\0' ? p.unit : "its unit") +
               " (the unit is in the key), got '" + text + "'";
    } else {
      *error = "'" + key + "' needs a finite number, got '" + text + "'";
    }
    return false;
  }
  const protocol::ParamStatus status = joint::check_parameter_value(p, d);
  if (status == protocol::ParamStatus::kNotInteger) {
    *error = "'" + key + "' needs an integer, got '" + text + "'";
    return false;
  }
  if (status != protocol::ParamStatus::kOk) {
    *error = "'" + key + "' = " + text + " is outside " + range_text(p);
    return false;
  }
  // A value that a float flushes to zero or to a subnormal would be lost.
  if (p.kind == FieldKind::kFloat && d != 0.0 &&
      std::fabs(d) < static_cast<double>(std::numeric_limits<float>::min())) {
    *error = "'" + key + "' is a float: " + text + " is below its smallest normal value";
    return false;
  }
  *out = d;
  return true;
}

std::string unknown_key_reason(const std::string& key) {
  const ParameterDef* p = joint::find_parameter(key.c_str());
  if (p != nullptr) {
    return "'" + key + "' is " + (p->read_only ? "read-only" : "the node's own parameter (set it over the bus)") +
           ", not a controller key";
  }
  // "mpc_limit.theta_max = 1.3": the key without its unit.
  for (std::size_t i = 0; i < joint::parameter_count(); ++i) {
    const ParameterDef& q = joint::parameters()[i];
    const std::string name = q.name;
    if (in_files(q) && name.size() > key.size() + 1 && name.compare(0, key.size(), key) == 0 &&
        name[key.size()] == '_') {
      return "unknown key '" + key + "': the unit is in the key, '" + name + "' (" + unit_column(q) + ")";
    }
  }
  return "unknown key '" + key + "'";
}

}  // namespace

std::string format_number(double v, bool is_float) {
  char buf[64];
  if (std::fabs(v) < 1e15 && std::floor(v) == v) {
    std::snprintf(buf, sizeof buf, "%.0f", v);  // integral values without an exponent ("500", not "5e+02")
    return buf;
  }
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    const double back = std::strtod(buf, nullptr);
    if (is_float ? static_cast<float>(back) == static_cast<float>(v) : back == v) break;
  }
  return buf;
}

const std::vector<ConfigKey>& controller_config_keys() {
  static const std::vector<ConfigKey> keys = [] {
    std::vector<ConfigKey> out;
    for (std::size_t i = 0; i < joint::parameter_count(); ++i) {
      const ParameterDef& p = joint::parameters()[i];
      if (in_files(p)) out.push_back(ConfigKey{p.name, unit_column(p), p.required});
    }
    return out;
  }();
  return keys;
}

bool set_controller_config_value(ControllerConfig* config, const std::string& key, const std::string& value,
                                 std::string* error) {
  const ParameterDef* p = find_file_parameter(key);
  if (p == nullptr) {
    *error = unknown_key_reason(key);
    return false;
  }
  double d = 0.0;
  if (!parse_value(*p, value, &d, error)) return false;
  p->set(config, d);
  return true;
}

bool get_controller_config_value(const ControllerConfig& config, const std::string& key, std::string* value) {
  const ParameterDef* p = find_file_parameter(key);
  if (p == nullptr) return false;
  *value = format_parameter_value(*p, p->get(config));
  return true;
}

std::string format_parameter_value(const joint::ParameterDef& p, double value) {
  switch (p.kind) {
    case FieldKind::kBool: return value != 0.0 ? "true" : "false";
    case FieldKind::kEnum: {
      const int i = static_cast<int>(value);
      return i >= 0 && i < p.enum_count ? p.enum_names[i] : "?";
    }
    case FieldKind::kFloat: return format_number(value, true);
    case FieldKind::kInt:
    case FieldKind::kNode:
    case FieldKind::kDouble: return format_number(value, false);
  }
  return "?";
}

std::vector<std::string> check_controller_config_text(const std::string& text, const std::string& source,
                                                      bool require_model) {
  std::vector<std::string> problems;
  std::vector<std::string> seen;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  auto trim = [](std::string t) {
    const auto b = t.find_first_not_of(" \t\r");
    if (b == std::string::npos) return std::string();
    const auto e = t.find_last_not_of(" \t\r");
    return t.substr(b, e - b + 1);
  };
  while (std::getline(in, line)) {
    ++number;
    const std::string where = source + " line " + std::to_string(number) + ": ";
    const std::string body = trim(line.substr(0, line.find('#')));
    if (body.empty()) continue;
    const auto eq = body.find('=');
    if (eq == std::string::npos) {
      problems.push_back(where + "expected 'key = value', got '" + body + "'");
      continue;
    }
    const std::string key = trim(body.substr(0, eq));
    const std::string value = trim(body.substr(eq + 1));
    if (key.empty() || value.empty()) {
      problems.push_back(where + "expected 'key = value', got '" + body + "'");
      continue;
    }
    bool duplicate = false;
    for (const std::string& k : seen) duplicate = duplicate || k == key;
    if (duplicate) {
      problems.push_back(where + "'" + key + "' given twice");
      continue;
    }
    seen.push_back(key);
    const ParameterDef* p = find_file_parameter(key);
    if (p == nullptr) {
      problems.push_back(where + unknown_key_reason(key));
      continue;
    }
    double d = 0.0;
    std::string reason;
    if (!parse_value(*p, value, &d, &reason)) problems.push_back(where + reason);
  }
  if (require_model) {
    for (const ConfigKey& k : controller_config_keys()) {
      bool present = false;
      for (const std::string& s : seen) present = present || s == k.key;
      if (k.required && !present) problems.push_back(source + ": missing required key '" + k.key + "'");
    }
  }
  return problems;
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
  for (const ConfigKey& k : controller_config_keys()) {
    if (k.required && entries.find(k.key) == entries.end()) {
      *error = source + ": missing required key '" + k.key + "'";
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
  for (const ConfigKey& k : controller_config_keys()) {
    std::string value;
    get_controller_config_value(config, k.key, &value);
    out += k.key + " = " + value + (k.unit.empty() ? "" : "  # " + k.unit) + "\n";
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
