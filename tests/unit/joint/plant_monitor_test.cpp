// The plant monitor's detectors on a small synthetic plant: a bladder whose pressure follows the valve
// command (dP/dt = gain * (|u| - deadband), the sign of u) with sensor noise, and an IMU on a still or
// turning link. Each detector fires on its fault and stays quiet on the healthy plant.
#include "softjoint/joint/plant_monitor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "softjoint/joint/joint_state.hpp"

namespace softjoint::joint {
namespace {

constexpr float kDt = 0.001f;
constexpr float kG = 9.80665f;
constexpr float kArm = 0.3f;

// Deterministic Gaussian-ish noise (sum of uniforms), no <random> state to seed.
struct Noise {
  uint32_t s = 12345u;
  float uniform() {
    s = s * 1664525u + 1013904223u;
    return static_cast<float>(s >> 8) / 16777216.0f - 0.5f;
  }
  float normal() { return (uniform() + uniform() + uniform() + uniform()) * 1.7320508f; }
};

float quantize(float v, float lsb) { return std::round(v / lsb) * lsb; }

struct Bench {
  PlantMonitorParams p;
  PlantMonitorState s;
  Noise noise;
  float pressure_kPa = 40.0f;
  float theta_rad = 0.35f;
  float rate_rad_per_s = 0.0f;
  float gyro_bias_rad_per_s = 0.01f;
  float tremor_amp_rad_per_s = 0.0f;  // an oscillation of the rate
  float tremor_Hz = 14.0f;
  float tremor_phase_rad = 0.0f;
  float t_s = 0.0f;
  float frozen_value = 0.0f;
  uint16_t bits = 0;

  // One tick. `gain_kPa_per_s`: what full command does to the pressure (0: stuck), `leak_kPa_per_s` drains
  // it.
  uint16_t step(float command, float gain_kPa_per_s, float leak_kPa_per_s = 0.0f,
                bool freeze_pressure = false) {
    const float frac = std::fmax(0.0f, (std::fabs(command) - 0.05f) / 0.95f);
    pressure_kPa += (std::copysign(frac, command) * gain_kPa_per_s - leak_kPa_per_s) * kDt;
    pressure_kPa = std::fmax(pressure_kPa, 0.0f);
    const float w = 2.0f * 3.14159265f * tremor_Hz;
    const float rate = rate_rad_per_s + tremor_amp_rad_per_s * std::sin(w * t_s + tremor_phase_rad);
    const float accel = tremor_amp_rad_per_s * w * std::cos(w * t_s + tremor_phase_rad);
    theta_rad += rate * kDt;
    t_s += kDt;
    PlantMonitorInputs in;
    in.dt_s = kDt;
    in.pressure_fresh = true;
    const float reading = quantize(pressure_kPa + 0.1f * noise.normal(), 0.053f);
    if (!freeze_pressure) frozen_value = reading;
    in.pressure_kPa[0] = freeze_pressure ? frozen_value : reading;
    in.pressure_kPa[1] = quantize(30.0f + 0.1f * noise.normal(), 0.053f);
    in.imu_fresh = true;
    in.imu.gyro_z_rad_per_s = quantize(rate + gyro_bias_rad_per_s + 0.004f * noise.normal(), 2.663e-4f);
    in.imu.accel_x_m_per_s2 =
        quantize(-kG * std::sin(theta_rad) + kArm * accel + 0.044f * noise.normal(), 1.2e-3f);
    in.imu.accel_y_m_per_s2 =
        quantize(kG * std::cos(theta_rad) - kArm * rate * rate + 0.044f * noise.normal(), 1.2e-3f);
    in.lever_arm_m = kArm;
    in.valve_command[0] = command;
    in.valve_command[1] = 0.06f;
    bits = plant_monitor_update(p, in, &s);
    return bits;
  }
  // Runs n ticks and returns the first tick (1-based) at which `bit` is set, 0 if never.
  int first(uint16_t bit, int n, float command, float gain, float leak = 0.0f, bool freeze = false) {
    for (int k = 1; k <= n; ++k) {
      if ((step(command, gain, leak, freeze) & bit) != 0) return k;
    }
    return 0;
  }
};

TEST(PlantMonitor, DefaultsAreValidAndBoundsHold) {
  EXPECT_EQ(validate(PlantMonitorParams{}), PlantMonitorParamsStatus::kOk);
  PlantMonitorParams p;
  p.gyro_bias_max_rad_per_s = 0.6f;  // beyond FirmwareLimits::kMaxGyroBiasBound_rad_per_s
  EXPECT_EQ(validate(p), PlantMonitorParamsStatus::kOutOfRange);
  p = PlantMonitorParams{};
  p.frozen_samples = 500;
  EXPECT_EQ(validate(p), PlantMonitorParamsStatus::kOutOfRange);
  p = PlantMonitorParams{};
  p.leak_command = 0.5f;
  EXPECT_EQ(validate(p), PlantMonitorParamsStatus::kOutOfRange);
  p = PlantMonitorParams{};
  p.leak_window_s = 5.0f;
  EXPECT_EQ(validate(p), PlantMonitorParamsStatus::kOutOfRange);
  p = PlantMonitorParams{};
  p.response_window_s = std::nanf("");
  EXPECT_EQ(validate(p), PlantMonitorParamsStatus::kNonFinite);
}

TEST(PlantMonitor, HealthyValveHoldsFillsAndVentsWithoutAFault) {
  Bench b;
  // A hold at the deadband plus the valve's own leak, a full fill, a full vent, a hold again.
  EXPECT_EQ(b.first(0xFFFF, 3000, 0.06f, 200.0f, 0.5f), 0);
  EXPECT_EQ(b.first(0xFFFF, 300, 1.0f, 200.0f), 0);
  EXPECT_EQ(b.first(0xFFFF, 300, -1.0f, 200.0f), 0);
  EXPECT_EQ(b.first(0xFFFF, 3000, 0.06f, 200.0f, 0.5f), 0);
}

TEST(PlantMonitor, StuckValveIsAPressureResponseFaultAfterSettleAndWindow) {
  Bench b;
  const int settle_and_window =
      static_cast<int>(std::lround((b.p.response_settle_s + b.p.response_window_s) / kDt));
  const int k = b.first(kFaultPressureResponse, 1000, 1.0f, 0.0f);
  EXPECT_GE(k, settle_and_window);
  EXPECT_LE(k, settle_and_window + 2);
  // Venting against a stuck spool, above the vent floor.
  Bench v;
  EXPECT_GT(v.first(kFaultPressureResponse, 1000, -1.0f, 0.0f), 0);
  // Below the vent floor venting is slow and not judged.
  Bench low;
  low.pressure_kPa = 5.0f;
  EXPECT_EQ(low.first(kFaultPressureResponse, 1000, -1.0f, 0.0f), 0);
}

TEST(PlantMonitor, BurstBladderFallsWhileFilling) {
  Bench b;
  EXPECT_GT(b.first(kFaultPressureResponse, 200, 1.0f, 50.0f, 150.0f), 0);
}

TEST(PlantMonitor, MotionRestartsTheResponseWindow) {
  Bench b;
  b.rate_rad_per_s = 1.0f;  // the bladders' volume changes: not judged
  EXPECT_EQ(b.first(kFaultPressureResponse, 1000, 1.0f, 0.0f), 0);
}

TEST(PlantMonitor, LeakIsASustainedCommandAtAHeldPressure) {
  Bench b;
  // The loop holds the pressure with 0.2 of command against a leak that eats what the valve gives.
  const float gain = 200.0f;
  const float leak = gain * (0.2f - 0.05f) / 0.95f;
  const int k = b.first(kFaultLeak, 1000, 0.2f, gain, leak);
  const int window = static_cast<int>(std::lround(b.p.leak_window_s / kDt));
  EXPECT_GE(k, window);
  EXPECT_LE(k, window + 1);
  // The same command with the pressure rising is a fill, not a leak.
  Bench fill;
  EXPECT_EQ(fill.first(kFaultLeak, 1000, 0.2f, gain), 0);
}

TEST(PlantMonitor, FrozenPressureAtTheNthIdenticalSample) {
  Bench b;
  b.step(0.06f, 200.0f, 0.5f);
  const int k = b.first(kFaultSensorFrozen, 100, 0.06f, 200.0f, 0.5f, true);
  // The sample before the freeze is the first of the identical run; a repeat counts only while the other
  // bladder's (noisy) reading moved, which it does 85 % of the time.
  EXPECT_GE(k, b.p.frozen_samples - 1);
  EXPECT_LE(k, 2 * b.p.frozen_samples);
}

TEST(PlantMonitor, SaturatedGyroIsNotFrozen) {
  PlantMonitorParams p;
  PlantMonitorState s;
  PlantMonitorInputs in;
  in.imu_fresh = true;
  in.imu.accel_y_m_per_s2 = kG;
  uint16_t bits = 0;
  for (int k = 0; k < 100; ++k) {
    in.imu.gyro_z_rad_per_s = 8.7266f;  // the rail
    in.imu.accel_x_m_per_s2 = 0.001f * static_cast<float>(k);
    in.imu.accel_y_m_per_s2 = kG + 0.001f * static_cast<float>(k % 7);
    bits |= plant_monitor_update(p, in, &s);
  }
  EXPECT_EQ(bits & kFaultSensorFrozen, 0);
  in.imu.gyro_z_rad_per_s = 1.0f;  // below the rail the same repetition is a freeze
  for (int k = 0; k < 100; ++k) {
    in.imu.accel_x_m_per_s2 = 0.001f * static_cast<float>(k);
    bits |= plant_monitor_update(p, in, &s);
  }
  EXPECT_NE(bits & kFaultSensorFrozen, 0);
}

TEST(PlantMonitor, GyroBiasStepAtRestIsSeenAndANormalBiasIsNot) {
  Bench ok;
  ok.gyro_bias_rad_per_s =
      0.1f;  // PLANT.md's MEMS bias, a 3-sigma part with the Monte Carlo's doubled spread
  EXPECT_EQ(ok.first(kFaultGyroBias, 3000, 0.06f, 200.0f, 0.5f), 0);
  Bench bad;
  bad.gyro_bias_rad_per_s = 0.5f;
  const int k = bad.first(kFaultGyroBias, 3000, 0.06f, 200.0f, 0.5f);
  EXPECT_GE(k, static_cast<int>(std::lround(bad.p.bias_window_s / kDt)));
  EXPECT_LE(k, static_cast<int>(std::lround(bad.p.bias_window_s / kDt)) + 1);
}

TEST(PlantMonitor, SteadyTurnAndTremorAreNotABias) {
  Bench turn;
  turn.rate_rad_per_s = 0.2f;
  EXPECT_EQ(turn.first(kFaultGyroBias, 3000, 0.06f, 200.0f, 0.5f), 0);
  // An oscillation of a hold, inside the still gate (0.28 rad/s peak to peak): at 14 Hz (the MPC's limit
  // cycle before its input-rate weight, controller_tuned.ini) and at 4 Hz (the joint's own pole pair). At 4
  // Hz it is 0.13 rad of accelerometer angle; without the link acceleration put back the quarters' means read
  // up to 0.28 rad/s of it as a rate over the 0.5 s window.
  for (int i = 0; i < 16; ++i) {
    Bench tremor;
    tremor.tremor_amp_rad_per_s = 0.14f;
    tremor.tremor_Hz = i < 8 ? 14.0f : 4.0f;
    tremor.tremor_phase_rad = 0.785f * static_cast<float>(i % 8);  // where in the cycle the windows fall
    EXPECT_EQ(tremor.first(kFaultGyroBias, 2000, 0.06f, 200.0f, 0.5f), 0)
        << tremor.tremor_Hz << " Hz, phase " << i % 8;
  }
}

}  // namespace
}  // namespace softjoint::joint
