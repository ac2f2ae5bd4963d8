#pragma once
// The plant monitor: the detectors for the plant faults that no age or range check sees (design/PLANT.md's
// stuck and leaking valve, burst bladder, supply drop, frozen sensor and gyro bias step). It judges only what
// the controller is handed -- the pressure and IMU samples -- and the valve commands in force while they were
// taken; it never reads the filter, so a retuned filter cannot move a detector. Once per inner tick; time
// (dt) and parameters are arguments, no heap. Four detectors, each a FaultBit:
//
// kFaultPressureResponse: a valve commanded hard (|u| >= response_command) without a break for
//   response_settle_s (the spool's lag plus the sensors' transport latency) and then response_window_s more,
//   and its bladder's pressure moved less than response_min_change_kPa the commanded way over that window: a
//   stuck spool, a burst bladder, a lost supply (the fill port then vents back into the supply). Venting is
//   judged only above response_vent_floor_kPa (venting stalls near 0 psig), and the window restarts while the
//   gyro reads more than max_still_rate_rad_per_s (the joint's motion changes the bladders' volume, hence
//   their pressure, as much as the valve does).
// kFaultLeak: the mean valve command over leak_window_s beyond +-leak_command while the pressure moved less
//   than leak_max_change_kPa and the gyro stayed under leak_still_rate_rad_per_s: the valve pays for air that
//   goes nowhere (a leak, or a spool stuck nearly closed). In a healthy hold the command sits at the deadband
//   plus the valve's own leak (about 0.06; at most 0.087 in the paper's experiments).
// kFaultSensorFrozen: a reading bit-identical for frozen_samples samples in a row, counting a repeat only
//   while a sibling reading moved (the other bladder's pressure; for the gyro the accelerometer and the
//   other way round), so that a world in which everything repeats (a noise-free test bench) is not judged. A
//   healthy sensor's noise (pressure 0.1 kPa = 2 ADC codes, 1 sigma) makes 20 repeats a < 1e-15 event. Not
//   judged: an IMU reading at its full scale (saturated, it repeats legitimately), a vented bladder below the
//   vent floor, an accelerometer with only one axis repeating (at rest g cos(theta) may sit on one code).
// kFaultGyroBias: the joint at a steady rate over bias_window_s (the gyro's spread under
//   max_still_spread_rad_per_s, the accelerometer within accel_norm_tolerance of g), the mean gyro reading
//   differs from the accelerometer angle's rate by more than gyro_bias_max_rad_per_s: a bias beyond any a
//   MEMS part has (PLANT.md: a few deg/s), a bias step.
// A detector's bit stays active until a later window of the same detector passes (frozen: until the reading
// changes), so a reset is refused while the evidence stands.

#include <cstdint>

#include "softjoint/estimation/imu_sample.hpp"

namespace softjoint::joint {

struct PlantMonitorParams {
  // Pressure response.
  float response_command = 0.7f;          // 1, |valve command| that must move the pressure
  float response_settle_s = 0.03f;        // s, spool lag (3 ms) + sensor latency (Monte Carlo: up to 20 ms)
  float response_window_s = 0.05f;        // s
  float response_min_change_kPa = 0.5f;   // kPa; a healthy valve at |u| 0.7 moves >= 2 kPa in 50 ms
  float response_vent_floor_kPa = 15.0f;  // kPa gauge, venting below this is not judged
  float max_still_rate_rad_per_s = 0.5f;  // rad/s, the pressure detectors judge only a joint slower than this
  // Leak.
  float leak_window_s = 0.2f;              // s
  float leak_command = 0.12f;              // 1, |mean valve command|
  float leak_max_change_kPa = 1.0f;        // kPa over the window: "the pressure holds"
  float leak_still_rate_rad_per_s = 0.1f;  // rad/s, the bladders' volume barely changes
  // Frozen sensors.
  int frozen_samples = 20;                  // samples in a row
  float gyro_full_scale_rad_per_s = 8.7f;   // rad/s, a reading >= 0.99 of it is saturated, not frozen
  float accel_full_scale_m_per_s2 = 39.2f;  // m/s^2, the same for the accelerometer axes
  // Gyro bias.
  // The accelerometer angle carries r thetaddot cos(theta) / g of link acceleration: a 4 Hz oscillation of
  // 0.14 rad/s inside the still gate is 0.13 rad of it, which the quarters' means alone read as up to
  // 0.28 rad/s of rate over 0.5 s (tests/unit/joint/plant_monitor_test.cpp). So each quarter's mean angle is
  // corrected by the quarter's mean thetaddot, which the gyro measures free of its bias: the difference of
  // its readings at the quarter's two ends, each a mean over bias_edge_s. 0.5 s: in the paper's experiments
  // the largest residual stays at 0.03 rad/s (0.25 s: 0.18 rad/s, too near the bound, for the matrix's bias
  // step seen 0.45 s after it instead of 0.7 s).
  float bias_window_s = 0.5f;               // s
  float bias_edge_s = 0.005f;               // s
  float gyro_bias_max_rad_per_s = 0.25f;    // rad/s (14 deg/s; PLANT.md's MEMS bias: a few deg/s)
  float max_still_spread_rad_per_s = 0.3f;  // rad/s, gyro max - min over the window: a steady rate
  // m/s^2; the link acceleration the correction puts back is allowed for, the rest (r thetadot^2, the
  // linearisation) must stay small: 2 m/s^2 is thetaddot up to 6.7 rad/s^2.
  float accel_norm_tolerance_m_per_s2 = 2.0f;
};

enum class PlantMonitorParamsStatus : uint8_t { kOk, kNonFinite, kOutOfRange };
// Every threshold finite and within its bounds (plant_monitor.cpp, the outer ones in firmware_limits.hpp):
// no window, run length or bias bound can be made long or loose enough to blind a detector.
PlantMonitorParamsStatus validate(const PlantMonitorParams& params);

struct PlantMonitorInputs {
  float dt_s = 0.001f;  // since the previous update
  bool pressure_fresh = false;
  float pressure_kPa[2] = {0.0f, 0.0f};
  bool imu_fresh = false;
  estimation::ImuSample imu;
  float lever_arm_m = 0.3f;  // the IMU's distance from the joint axis (the filter's lever_arm_m)
  float valve_command[2] = {-1.0f, -1.0f};  // the commands in force since the previous update
};

// Per bladder: the pressure-response and leak windows.
struct PressureChannelState {
  float hard_s = 0.0f;  // time the command has been hard in one direction
  int direction = 0;    // +1 fill, -1 vent, 0 neither
  bool window_open = false;
  float window_s = 0.0f;
  float window_start_kPa = 0.0f;
  bool response_fault = false;
  float leak_s = 0.0f;
  float leak_command_sum_s = 0.0f;
  float leak_start_kPa = 0.0f;
  float leak_min_kPa = 0.0f;  // the window's lowest and highest pressure
  float leak_max_kPa = 0.0f;
  float leak_rate_peak = 0.0f;  // |gyro| peak in the leak window, rad/s
  bool leak_fault = false;
};

struct FrozenChannelState {
  float last = 0.0f;
  bool has_last = false;
  uint32_t repeats = 0;  // samples equal to the one before, in a row
  bool frozen = false;   // repeats + 1 >= frozen_samples
};

struct BiasWindowState {
  float elapsed_s = 0.0f;
  float gyro_sum_s = 0.0f;  // integral of the gyro reading, rad
  float gyro_min = 0.0f, gyro_max = 0.0f;
  float angle_first_sum = 0.0f, angle_last_sum = 0.0f;  // accelerometer angle, first and last quarter
  uint32_t first_n = 0, last_n = 0;
  // Gyro sums over the four edges: the first quarter's start and end, the last quarter's start and end.
  float edge_sum[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  uint32_t edge_n[4] = {0, 0, 0, 0};
  bool still = true;
  bool fault = false;
};

struct PlantMonitorState {
  PressureChannelState pressure[2];
  float last_pressure_kPa[2] = {0.0f, 0.0f};
  bool has_pressure = false;
  float last_gyro_rad_per_s = 0.0f;  // the gyro reading the still gates use
  FrozenChannelState frozen[5];      // pressure 0, pressure 1, gyro, accel x, accel y
  BiasWindowState bias;
};

// Advances the detectors by one inner tick and returns the FaultBit set they hold active.
uint16_t plant_monitor_update(const PlantMonitorParams& params, const PlantMonitorInputs& inputs,
                              PlantMonitorState* state);
// The bits active in a state, without advancing it.
uint16_t plant_monitor_faults(const PlantMonitorState& state);

}  // namespace softjoint::joint
