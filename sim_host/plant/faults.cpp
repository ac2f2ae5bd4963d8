#include "faults.hpp"

#include <cmath>
#include <sstream>

#include "kv_file.hpp"

namespace softjoint::sim {
namespace {

constexpr FaultType kAllTypes[] = {
    FaultType::kValveStuck,    FaultType::kValveLeak,   FaultType::kBurstBladder,  FaultType::kSensorDropout,
    FaultType::kSensorFreeze,  FaultType::kSensorDrift, FaultType::kSensorNaN,     FaultType::kGyroBiasStep,
    FaultType::kSupplyDrop,    FaultType::kExternalTorquePulse,
};

bool is_valve_fault(FaultType t) {
  return t == FaultType::kValveStuck || t == FaultType::kValveLeak || t == FaultType::kBurstBladder;
}
bool is_sensor_fault(FaultType t) {
  return t == FaultType::kSensorDropout || t == FaultType::kSensorFreeze || t == FaultType::kSensorDrift ||
         t == FaultType::kSensorNaN;
}

}  // namespace

const char* to_string(FaultType type) {
  switch (type) {
    case FaultType::kValveStuck: return "valve_stuck";
    case FaultType::kValveLeak: return "valve_leak";
    case FaultType::kBurstBladder: return "burst_bladder";
    case FaultType::kSensorDropout: return "sensor_dropout";
    case FaultType::kSensorFreeze: return "sensor_freeze";
    case FaultType::kSensorDrift: return "sensor_drift";
    case FaultType::kSensorNaN: return "sensor_nan";
    case FaultType::kGyroBiasStep: return "gyro_bias_step";
    case FaultType::kSupplyDrop: return "supply_drop";
    case FaultType::kExternalTorquePulse: return "external_torque_pulse";
  }
  return "unknown";
}

bool validate_fault(const FaultEvent& f, std::string* error) {
  if (!std::isfinite(f.start_s) || !std::isfinite(f.duration_s) || !std::isfinite(f.magnitude)) {
    *error = "fault times and magnitude must be finite";
    return false;
  }
  if (f.duration_s <= 0.0) {
    *error = "fault duration must be > 0 s";
    return false;
  }
  const int max_channel = is_valve_fault(f.type) ? 1 : is_sensor_fault(f.type) ? 3 : 0;
  if (f.channel < 0 || f.channel > max_channel) {
    *error = std::string(to_string(f.type)) + ": channel must be in [0, " + std::to_string(max_channel) + "]";
    return false;
  }
  if (f.type == FaultType::kValveStuck && std::fabs(f.magnitude) > 1.0) {
    *error = "valve_stuck: spool position must be in [-1, 1]";
    return false;
  }
  if ((f.type == FaultType::kValveLeak || f.type == FaultType::kBurstBladder || f.type == FaultType::kSupplyDrop) &&
      f.magnitude < 0.0) {
    *error = std::string(to_string(f.type)) + ": magnitude must be >= 0";
    return false;
  }
  return true;
}

bool parse_fault(const std::string& text, FaultEvent* out, std::string* error) {
  std::istringstream in(text);
  std::string type_name, channel, start, duration, magnitude, extra;
  if (!(in >> type_name >> channel >> start >> duration >> magnitude) || (in >> extra)) {
    *error = "expected 'TYPE CHANNEL START_S DURATION_S MAGNITUDE', got '" + text + "'";
    return false;
  }
  FaultEvent f;
  bool found = false;
  for (FaultType t : kAllTypes) {
    if (type_name == to_string(t)) {
      f.type = t;
      found = true;
    }
  }
  if (!found) {
    *error = "unknown fault type '" + type_name + "'";
    return false;
  }
  double ch = 0.0;
  // The channel is range-checked before it is narrowed to int (validate_fault checks it against the plant).
  if (!parse_double(channel, &ch) || ch != std::floor(ch) || std::fabs(ch) > 1000.0 ||
      !parse_double(start, &f.start_s) ||
      !parse_double(duration, &f.duration_s) || !parse_double(magnitude, &f.magnitude)) {
    *error = "fault '" + text + "': channel must be an integer and times/magnitude numbers";
    return false;
  }
  f.channel = static_cast<int>(ch);
  if (!validate_fault(f, error)) return false;
  *out = f;
  return true;
}

}  // namespace softjoint::sim
