#pragma once
// The safety supervisor: once per inner tick it looks at the ages and values of everything the joint depends on
// and returns the fault bits that are active now. The state machine latches them; the same tick's valve output
// is then the safe one, so a fault reaches the valves within the tick it is seen (at most 2 inner ticks after
// the cause, counting the tick whose sample is missing).

#include <cstdint>

#include "softjoint/estimation/imu_sample.hpp"
#include "softjoint/joint/joint_state.hpp"
#include "softjoint/joint/plant_monitor.hpp"

namespace softjoint::joint {

struct SupervisorParams {
  float command_timeout_s = 0.5f;   // armed joint without an operator command for longer: fault
  float max_sensor_age_s = 0.003f;  // a pressure or IMU sample older than this is stale
  float over_pressure_kPa = 145.0f; // a measured bladder pressure above this: vent
  PlantMonitorParams monitor;       // the plant-fault detectors (plant_monitor.hpp)
};

enum class SupervisorParamsStatus : uint8_t {
  kOk,
  kNonFinite,
  kCommandTimeoutOutOfRange,  // must be in (0, FirmwareLimits::kMaxCommandTimeout_s]
  kSensorAgeOutOfRange,       // must be in (0, FirmwareLimits::kMaxSensorAge_s]
  kOverPressureOutOfRange,    // must be in (0, FirmwareLimits::kOverPressure_kPa]
  kMonitorInvalid,            // a plant-monitor threshold non-finite or outside its bounds (plant_monitor.cpp)
};

SupervisorParamsStatus validate(const SupervisorParams& params);
const char* to_string(SupervisorParamsStatus status);

// Everything the supervisor judges, with the time of the tick. Times are microseconds on the caller's clock;
// a "last_*_us" of the same tick means "fresh".
struct SupervisorInputs {
  uint64_t now_us = 0;
  uint64_t last_command_us = 0;   // last operator command or heartbeat
  uint64_t last_pressure_us = 0;  // last pressure sample (both bladders arrive together)
  uint64_t last_imu_us = 0;
  bool pressure_received = true;  // false until the first pressure sample: stale
  bool imu_received = true;       // false until the first IMU sample: stale
  float pressure_kPa[2] = {0.0f, 0.0f};
  estimation::ImuSample imu;
  float theta_estimate_rad = 0.0f;
  float thetadot_estimate_rad_per_s = 0.0f;
  bool armed = false;        // command timeouts apply only to an armed joint
  bool mpc_running = false;  // the MPC's health matters only in the MPC modes
  bool mpc_trouble = false;  // the MPC reported numerical trouble, or its last solution is too old
};

// Returns the FaultBit set active at inputs.now_us.
uint16_t active_faults(const SupervisorParams& params, const SupervisorInputs& inputs);

}  // namespace softjoint::joint
