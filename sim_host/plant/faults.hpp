#pragma once
// Schedulable faults. Each is active for start_s <= t < start_s + duration_s and has one magnitude whose
// unit depends on the type (SI, as the plant):
//   kValveStuck          channel 0|1  spool held at position `magnitude` (-1..1) whatever the command
//   kValveLeak           channel 0|1  extra always-open vent, conductance = magnitude * C
//   kBurstBladder        channel 0|1  a hole: vent conductance = magnitude * C (>= 2 and pressure cannot build)
//   kSensorDropout       channel s    no new samples: value held, valid flag false
//   kSensorFreeze        channel s    value frozen at its last value, still flagged valid
//   kSensorDrift         channel s    offset growing at `magnitude` per second (Pa/s, rad/s^2, m/s^3)
//   kSensorNaN           channel s    the value reads NaN (flag still valid: the consumer has to notice)
//   kGyroBiasStep        (channel 0)  gyro bias + magnitude rad/s
//   kSupplyDrop          (channel 0)  supply pressure - magnitude Pa
//   kExternalTorquePulse (channel 0)  external torque + magnitude N m (adds to set_external_torque_Nm)
// Sensor channels s: 0 = pressure sensor 0, 1 = pressure sensor 1, 2 = gyro, 3 = accelerometer.

#include <string>

namespace softjoint::sim {

enum class FaultType {
  kValveStuck,
  kValveLeak,
  kBurstBladder,
  kSensorDropout,
  kSensorFreeze,
  kSensorDrift,
  kSensorNaN,
  kGyroBiasStep,
  kSupplyDrop,
  kExternalTorquePulse,
};

inline constexpr int kSensorPressure0 = 0;
inline constexpr int kSensorPressure1 = 1;
inline constexpr int kSensorGyro = 2;
inline constexpr int kSensorAccel = 3;

struct FaultEvent {
  FaultType type = FaultType::kValveStuck;
  int channel = 0;
  double start_s = 0.0;
  double duration_s = 0.0;
  double magnitude = 0.0;

  bool active_at(double t_s) const { return t_s >= start_s && t_s < start_s + duration_s; }
};

// Channel in range for the type, finite times, duration > 0, magnitude sensible (stuck in [-1,1], leak >= 0).
bool validate_fault(const FaultEvent& fault, std::string* error);

// "TYPE CHANNEL START_S DURATION_S MAGNITUDE", e.g. "valve_stuck 0 2.0 1.5 0.4". TYPE is the enum name in
// snake case without the k: valve_stuck, valve_leak, burst_bladder, sensor_dropout, sensor_freeze,
// sensor_drift, sensor_nan, gyro_bias_step, supply_drop, external_torque_pulse.
bool parse_fault(const std::string& text, FaultEvent* out, std::string* error);

const char* to_string(FaultType type);

}  // namespace softjoint::sim
