#pragma once
// Limits compiled into the firmware. Parameters set over the bus are checked against these and refused when they
// would exceed them: no bus message can raise a limit, because none of these is writable at run time.

namespace softjoint::joint {

struct FirmwareLimits {
  // Actuation bladders are rated 0-20 psig (138 kPa); the valves' supply is 25 psig.
  static constexpr float kMaxPressure_kPa = 138.0f;
  // A measured pressure above this is over-pressure: the joint vents and latches a fault.
  static constexpr float kOverPressure_kPa = 150.0f;
  // The sensors are 0-30 psig parts; readings outside this band are physically implausible.
  static constexpr float kSensorMin_kPa = -15.0f;
  static constexpr float kSensorMax_kPa = 215.0f;
  // The joint's mechanical range is +/-80 deg; commands are limited inside it.
  static constexpr float kMaxAbsAngle_rad = 1.3963f;  // 80 deg
  // Longest command silence (operator heartbeat or setpoint) the joint tolerates when armed.
  static constexpr float kMaxCommandTimeout_s = 2.0f;
  // Longest sensor silence before a sample is stale.
  static constexpr float kMaxSensorAge_s = 0.005f;
  // IMU rate beyond which a gyro reading is implausible (the joint cannot turn this fast).
  static constexpr float kMaxGyro_rad_per_s = 35.0f;
  // The plant monitor (plant_monitor.hpp) can be made more sensitive, never blind: no window longer than this,
  static constexpr float kMaxMonitorWindow_s = 1.0f;
  // no frozen-sensor run longer than this many samples,
  static constexpr unsigned kMaxFrozenSamples = 200;
  // no gyro bias bound above this (29 deg/s),
  static constexpr float kMaxGyroBiasBound_rad_per_s = 0.5f;
  // no pressure-response or leak threshold that a stuck spool or a 0.3 C leak would pass.
  static constexpr float kMaxResponseChange_kPa = 5.0f;
  static constexpr float kMaxLeakCommand = 0.3f;
};

}  // namespace softjoint::joint
