#pragma once
// The joint's parameters, every one declared once (core/src/joint/parameter_table.cpp): its name in the parameter
// files, its bus id, its unit (the controller's internal unit), its bus type, the range a file or the bus may set
// it to, its default, whether the firmware persists it and whether it is read-only. From this one table come
// ControllerConfig{}'s defaults (the configuration that ships), the parameter-file loader and writer
// (sim_host/closed_loop), JointNode's get and set, `./softjoint params` and, through its JSON (protocol/params.json),
// the protocol's parameter list, the DBC, PROTOCOL.md and ctl's list.
//
// Ranges whose bound is a firmware limit (firmware_limits.hpp) use it: the table is compiled in, so no bus message
// can widen them. JointController::configure() still judges the whole configuration (relations between values).
// On the boards the names and units are empty strings (SOFTJOINT_PARAMETER_TEXT=0): their bus speaks ids.

#include <cstddef>
#include <cstdint>

#include "softjoint/joint/controller_config.hpp"
#include "softjoint/protocol/messages.hpp"

namespace softjoint::joint {

// The bus ids that code other than the table needs by name (JointNode's own parameters and the bladder limits
// that carry over to the stiffness targets); the table declares them with these constants.
namespace param_id {
inline constexpr uint16_t kNodeId = 1;
inline constexpr uint16_t kTelemetryRateHz = 2;
inline constexpr uint16_t kPressureMinKPa = 22;
inline constexpr uint16_t kPressureMaxKPa = 23;
inline constexpr uint16_t kFirmwareBuild = 50;
}  // namespace param_id

// How a value travels on the bus (always as a float32; integers are exact below 2^24).
enum class ParamType : uint8_t { kFloat32, kUint32, kInt32, kBool };
const char* to_string(ParamType type);

// The C type of the field a parameter fills (what a parameter file holds exactly).
enum class FieldKind : uint8_t { kFloat, kDouble, kInt, kBool, kEnum, kNode };

// Fields ordered widest first (48 bytes a parameter; 97 of them in the firmware's flash).
struct ParameterDef {
  double min;           // inclusive
  double max;
  double default_value; // the value ControllerConfig{} (or JointNodeSettings{}) holds, exactly
  const char* name;     // as in the parameter files (prefix.member, the unit in the name)
  const char* unit;     // "" for counts, booleans and enumerations
  const char* const* enum_names;  // kEnum: the names of values 0..enum_count-1
  uint16_t bus_id;      // stable: new parameters are appended
  uint16_t offset;      // of the ControllerConfig field (a standard-layout struct), in bytes; kNode: none
  ParamType type;
  FieldKind kind;
  uint8_t field_bytes;  // sizeof the field (an enumeration's underlying type)
  uint8_t enum_count;
  bool persisted;       // survives a restart when it differs from its default: every writable parameter
  bool read_only;       // never set over the bus or by a file (firmware_build)
  bool required;        // a parameter file must give it (the identified joint model)
  bool disarmed_only;   // set only while disarmed (every parameter today)

  // Whether it fills a ControllerConfig field (false for the node's own parameters: node id, telemetry rate,
  // build). get and set only for those; set takes a value check_parameter_value() accepted.
  bool fills_config() const { return kind != FieldKind::kNode; }
  double get(const ControllerConfig& config) const;
  void set(ControllerConfig* config, double value) const;
};

// The table, in bus-id order of declaration.
const ParameterDef* parameters();
std::size_t parameter_count();

// nullptr when none has this bus id / name.
const ParameterDef* find_parameter(uint16_t bus_id);
const ParameterDef* find_parameter(const char* name);

// Whether `value` may be stored: kOk, kOutOfRange (outside [min, max], NaN or infinite), kNotInteger (a fraction
// for an integer, boolean or enumeration). Does not look at read_only or the joint's state.
protocol::ParamStatus check_parameter_value(const ParameterDef& def, double value);
// check_parameter_value plus read_only and the armed rule.
protocol::ParamStatus check_parameter_set(const ParameterDef& def, double value, bool armed);

// The number of persisted parameters (the firmware's ParameterRecord must hold them all, each changed).
std::size_t persisted_parameter_count();

// A 24-bit hash (FNV-1a, folded) of every parameter's id and default: the firmware_build parameter, so the bus
// says which compiled-in configuration an image carries.
uint32_t default_configuration_hash();

}  // namespace softjoint::joint
