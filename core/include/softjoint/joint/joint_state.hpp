#pragma once
// The joint's states, modes and fault bits, shared by the state machine, the supervisor and the CAN heartbeat.

#include <cstdint>

namespace softjoint::joint {

enum class JointState : uint8_t {
  kBoot = 0,        // parameters not yet validated; valves vent
  kIdle = 1,        // disarmed; valves vent; parameters may change
  kArmed = 2,       // armed, mode kVent: valves vent, waiting for a closed-loop mode
  kClosedLoop = 3,  // armed and running the selected mode
  kFault = 4,       // a fault is latched; valves in their safe state until an explicit reset
};

enum class ControlMode : uint8_t {
  kVent = 0,                  // both valves open to exhaust
  kHoldPressures = 1,         // the PID loops hold the pressures measured when the mode was entered
  kPositionStiffnessMpc = 2,  // the paper's 4-state MPC
  kBaselineMpc = 3,           // the 2-state MPC of the earlier work
  kDirectPressure = 4,        // the PID loops track operator-given P_D0, P_D1
};
inline constexpr int kControlModeCount = 5;

// What the valves do while the joint is not running a mode.
enum class SafeAction : uint8_t {
  kNone = 0,          // no override: the mode runs
  kVent = 1,          // command both valves to full exhaust
  kHoldPressures = 2, // the PID loops hold the last safe desired pressures
};

// Latched fault bits, reported in the heartbeat.
enum FaultBit : uint16_t {
  kFaultCommandTimeout = 1u << 0,
  kFaultPressureStale = 1u << 1,
  kFaultImuStale = 1u << 2,
  kFaultSensorImplausible = 1u << 3,
  kFaultOverPressure = 1u << 4,
  kFaultNonFinite = 1u << 5,
  kFaultMpcTrouble = 1u << 6,
  kFaultEmergencyStop = 1u << 7,
  kFaultInvalidParameters = 1u << 8,
  kFaultClock = 1u << 9,  // tick times that step back or jump, persistently (JointController::run_tick)
  // The plant monitor's detectors (plant_monitor.hpp).
  kFaultPressureResponse = 1u << 10,  // a hard valve command does not move its pressure: stuck, burst, no supply
  kFaultLeak = 1u << 11,              // a sustained valve command holds a pressure that should move: a leak
  kFaultSensorFrozen = 1u << 12,      // a reading bit-identical for too many samples
  kFaultGyroBias = 1u << 13,          // the gyro disagrees with the accelerometer at rest: a bias step
};

const char* to_string(JointState state);
const char* to_string(ControlMode mode);

}  // namespace softjoint::joint
