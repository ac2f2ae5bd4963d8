#include "softjoint/joint/safety_supervisor.hpp"

#include <cmath>

#include "softjoint/joint/firmware_limits.hpp"

namespace softjoint::joint {
namespace {

bool in_open_closed(float value, float upper) { return value > 0.0f && value <= upper; }

// Age in seconds of a timestamp; a timestamp from the future (a clock glitch) counts as stale too.
bool older_than(uint64_t now_us, uint64_t then_us, float limit_s) {
  if (then_us > now_us) return true;
  return static_cast<float>(now_us - then_us) * 1e-6f > limit_s;
}

}  // namespace

SupervisorParamsStatus validate(const SupervisorParams& p) {
  if (!std::isfinite(p.command_timeout_s) || !std::isfinite(p.max_sensor_age_s) ||
      !std::isfinite(p.over_pressure_kPa)) {
    return SupervisorParamsStatus::kNonFinite;
  }
  if (!in_open_closed(p.command_timeout_s, FirmwareLimits::kMaxCommandTimeout_s)) {
    return SupervisorParamsStatus::kCommandTimeoutOutOfRange;
  }
  if (!in_open_closed(p.max_sensor_age_s, FirmwareLimits::kMaxSensorAge_s)) {
    return SupervisorParamsStatus::kSensorAgeOutOfRange;
  }
  if (!in_open_closed(p.over_pressure_kPa, FirmwareLimits::kOverPressure_kPa)) {
    return SupervisorParamsStatus::kOverPressureOutOfRange;
  }
  if (validate(p.monitor) != PlantMonitorParamsStatus::kOk) return SupervisorParamsStatus::kMonitorInvalid;
  return SupervisorParamsStatus::kOk;
}

const char* to_string(SupervisorParamsStatus status) {
  switch (status) {
    case SupervisorParamsStatus::kOk: return "ok";
    case SupervisorParamsStatus::kNonFinite: return "a supervisor parameter is NaN or infinite";
    case SupervisorParamsStatus::kCommandTimeoutOutOfRange: return "command timeout outside (0, 2] s";
    case SupervisorParamsStatus::kSensorAgeOutOfRange: return "sensor age limit outside (0, 5] ms";
    case SupervisorParamsStatus::kOverPressureOutOfRange: return "over-pressure limit outside (0, 150] kPa";
    case SupervisorParamsStatus::kMonitorInvalid: return "a plant-monitor threshold is non-finite or out of bounds";
  }
  return "unknown";
}

uint16_t active_faults(const SupervisorParams& p, const SupervisorInputs& in) {
  uint16_t faults = 0;
  const float values[] = {in.pressure_kPa[0],        in.pressure_kPa[1],        in.imu.gyro_z_rad_per_s,
                          in.imu.accel_x_m_per_s2,   in.imu.accel_y_m_per_s2,   in.theta_estimate_rad,
                          in.thetadot_estimate_rad_per_s};
  for (float v : values) {
    if (!std::isfinite(v)) faults |= kFaultNonFinite;
  }
  if (in.armed && older_than(in.now_us, in.last_command_us, p.command_timeout_s)) {
    faults |= kFaultCommandTimeout;
  }
  if (!in.pressure_received || older_than(in.now_us, in.last_pressure_us, p.max_sensor_age_s)) {
    faults |= kFaultPressureStale;
  }
  if (!in.imu_received || older_than(in.now_us, in.last_imu_us, p.max_sensor_age_s)) faults |= kFaultImuStale;
  for (float pressure : in.pressure_kPa) {
    // NaN compares false everywhere, so it is only counted as non-finite above.
    if (pressure > p.over_pressure_kPa) faults |= kFaultOverPressure;
    if (pressure < FirmwareLimits::kSensorMin_kPa || pressure > FirmwareLimits::kSensorMax_kPa) {
      faults |= kFaultSensorImplausible;
    }
  }
  if (std::fabs(in.imu.gyro_z_rad_per_s) > FirmwareLimits::kMaxGyro_rad_per_s) faults |= kFaultSensorImplausible;
  if (in.mpc_running && in.mpc_trouble) faults |= kFaultMpcTrouble;
  return static_cast<uint16_t>(faults);
}

}  // namespace softjoint::joint
