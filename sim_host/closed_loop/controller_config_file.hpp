#pragma once
// Loads a joint::ControllerConfig from a controller parameter file (the format tools/sysid writes,
// sim_host/params/controller_identified.ini) plus "key=value" overrides.
//
// The keys, their units, ranges and defaults are the parameter table's (core: joint/parameter_table.hpp): every
// parameter that fills a ControllerConfig field is a key (prefix.member, units in the name), and keeps the
// table's default (ControllerConfig{}) when absent. The file must hold the keys the table marks required (the
// eight JointParams keys): the model is never defaulted silently. Unknown keys are errors. Enumerations take
// names (mpc_model = equilibrium_plane | paper, ...); booleans take true | false.
//
// Errors say where: "FILE line N: reason" or "override 'k=v': reason". The loader checks syntax, value types and
// the table's range of each key; JointController::configure() judges the whole (it returns a ConfigError).

#include <string>
#include <vector>

#include "kv_file.hpp"
#include "softjoint/joint/controller_config.hpp"
#include "softjoint/joint/parameter_table.hpp"

namespace softjoint::closed_loop {

struct ConfigKey {
  std::string key;
  std::string unit;
  bool required;  // the joint model's keys
};

// Every key the loader accepts, in the table's order; `unit` is the unit, or the choices of a boolean or an
// enumeration.
const std::vector<ConfigKey>& controller_config_keys();

// Sets one field. False with a reason for an unknown key or a value of the wrong type.
bool set_controller_config_value(joint::ControllerConfig* config, const std::string& key, const std::string& value,
                                 std::string* error);

// The current value of a key as text that set_controller_config_value() reads back to the same value.
// False for an unknown key.
bool get_controller_config_value(const joint::ControllerConfig& config, const std::string& key, std::string* value);

// The shortest decimal text that the loader reads back to exactly `v` (as a float through double when
// `is_float`, as set_controller_config_value converts it); integral values without an exponent.
std::string format_number(double v, bool is_float);

// A table value as a file writes it (the shortest text that reads back to the same value; names for
// enumerations, true/false for booleans).
std::string format_parameter_value(const joint::ParameterDef& p, double value);

// Every bad line of a parameter file, each "SOURCE line N: reason" (syntax, a key given twice, an unknown key, a
// key without its unit, a value of the wrong type, with a unit in it, or outside the table's range), plus the
// required keys that are missing when `require_model`. Empty when the file is good.
std::vector<std::string> check_controller_config_text(const std::string& text, const std::string& source,
                                                      bool require_model);

// Applies parsed entries on top of *config (required keys are not checked). `source` names the origin in errors.
bool apply_controller_config_entries(const sim::KvMap& entries, const std::string& source,
                                     joint::ControllerConfig* config, std::string* error);

// Starts from ControllerConfig{}, applies the file (all required keys must be present), then the overrides.
// *config is only written on success.
bool load_controller_config(const std::string& path, const std::vector<std::string>& overrides,
                            joint::ControllerConfig* config, std::string* error);

// The same from text (for tests and for embedded configurations); `source` names it in errors.
bool load_controller_config_text(const std::string& text, const std::string& source,
                                 const std::vector<std::string>& overrides, joint::ControllerConfig* config,
                                 std::string* error);

// Every key with its current value, one "key = value  # unit" line each: a complete file that loads back to
// the same configuration (the runner writes it beside each run's logs).
std::string format_controller_config(const joint::ControllerConfig& config);

// Why JointController::configure() refused `config` with `error`, naming the key, its value and the limit it broke
// where the check is one of a single key against a compiled firmware limit (the supervisor's and the MPC's
// limits); otherwise the ConfigError's text.
std::string describe_config_error(const joint::ControllerConfig& config, joint::ConfigError error);

// sim_host/params/<name> in the source tree (absolute path fixed at configure time).
std::string controller_params_path(const std::string& file_name);

}  // namespace softjoint::closed_loop
