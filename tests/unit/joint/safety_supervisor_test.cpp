#include "softjoint/joint/safety_supervisor.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "softjoint/joint/firmware_limits.hpp"

namespace softjoint::joint {
namespace {

SupervisorInputs healthy(uint64_t now_us) {
  SupervisorInputs in;
  in.now_us = now_us;
  in.last_command_us = now_us;
  in.last_pressure_us = now_us;
  in.last_imu_us = now_us;
  in.pressure_kPa[0] = 60.0f;
  in.pressure_kPa[1] = 50.0f;
  in.imu.accel_y_m_per_s2 = 9.8f;
  in.armed = true;
  in.mpc_running = true;
  return in;
}

TEST(SafetySupervisor, HealthyInputsRaiseNothing) {
  EXPECT_EQ(active_faults(SupervisorParams{}, healthy(1000000)), 0);
}

TEST(SafetySupervisor, CommandTimeoutOnlyWhenArmed) {
  SupervisorParams p;
  p.command_timeout_s = 0.5f;
  SupervisorInputs in = healthy(2000000);
  in.last_command_us = 2000000 - 500000;
  EXPECT_EQ(active_faults(p, in), 0);  // exactly at the limit is still fresh
  in.last_command_us = 2000000 - 501000;
  EXPECT_EQ(active_faults(p, in), kFaultCommandTimeout);
  in.armed = false;
  EXPECT_EQ(active_faults(p, in), 0);
}

TEST(SafetySupervisor, StaleSensorsAfterTheirAgeLimit) {
  SupervisorParams p;
  p.max_sensor_age_s = 0.002f;
  SupervisorInputs in = healthy(10000);
  in.last_pressure_us = 10000 - 2000;
  EXPECT_EQ(active_faults(p, in), 0);
  in.last_pressure_us = 10000 - 3000;
  EXPECT_EQ(active_faults(p, in), kFaultPressureStale);
  in = healthy(10000);
  in.last_imu_us = 10000 - 3000;
  EXPECT_EQ(active_faults(p, in), kFaultImuStale);
  in = healthy(10000);
  in.last_imu_us = 20000;  // a timestamp from the future is not trusted
  EXPECT_EQ(active_faults(p, in), kFaultImuStale);
  in = healthy(10000);
  in.pressure_received = false;  // never heard from
  in.imu_received = false;
  EXPECT_EQ(active_faults(p, in), kFaultPressureStale | kFaultImuStale);
}

TEST(SafetySupervisor, OverPressureAndImplausibleReadings) {
  SupervisorParams p;
  p.over_pressure_kPa = 140.0f;
  SupervisorInputs in = healthy(5000);
  in.pressure_kPa[1] = 141.0f;
  EXPECT_EQ(active_faults(p, in), kFaultOverPressure);
  in.pressure_kPa[1] = 300.0f;
  EXPECT_EQ(active_faults(p, in), kFaultOverPressure | kFaultSensorImplausible);
  in = healthy(5000);
  in.pressure_kPa[0] = -40.0f;
  EXPECT_EQ(active_faults(p, in), kFaultSensorImplausible);
  in = healthy(5000);
  in.imu.gyro_z_rad_per_s = -50.0f;
  EXPECT_EQ(active_faults(p, in), kFaultSensorImplausible);
}

TEST(SafetySupervisor, NonFiniteAnywhereIsAFault) {
  const SupervisorParams p;
  for (int field = 0; field < 7; ++field) {
    SupervisorInputs in = healthy(5000);
    const float nan = std::nanf("");
    switch (field) {
      case 0: in.pressure_kPa[0] = nan; break;
      case 1: in.pressure_kPa[1] = INFINITY; break;
      case 2: in.imu.gyro_z_rad_per_s = nan; break;
      case 3: in.imu.accel_x_m_per_s2 = nan; break;
      case 4: in.imu.accel_y_m_per_s2 = -INFINITY; break;
      case 5: in.theta_estimate_rad = nan; break;
      default: in.thetadot_estimate_rad_per_s = nan; break;
    }
    EXPECT_TRUE(active_faults(p, in) & kFaultNonFinite) << "field " << field;
  }
}

TEST(SafetySupervisor, MpcTroubleMattersOnlyWhileTheMpcRuns) {
  SupervisorInputs in = healthy(5000);
  in.mpc_trouble = true;
  EXPECT_EQ(active_faults(SupervisorParams{}, in), kFaultMpcTrouble);
  in.mpc_running = false;
  EXPECT_EQ(active_faults(SupervisorParams{}, in), 0);
}

TEST(SafetySupervisorParams, LimitsFromTheFirmwareCannotBeExceeded) {
  EXPECT_EQ(validate(SupervisorParams{}), SupervisorParamsStatus::kOk);
  SupervisorParams p;
  p.over_pressure_kPa = FirmwareLimits::kOverPressure_kPa + 1.0f;
  EXPECT_EQ(validate(p), SupervisorParamsStatus::kOverPressureOutOfRange);
  p = SupervisorParams{};
  p.command_timeout_s = 10.0f;
  EXPECT_EQ(validate(p), SupervisorParamsStatus::kCommandTimeoutOutOfRange);
  p.command_timeout_s = 0.0f;
  EXPECT_EQ(validate(p), SupervisorParamsStatus::kCommandTimeoutOutOfRange);
  p = SupervisorParams{};
  p.max_sensor_age_s = 1.0f;
  EXPECT_EQ(validate(p), SupervisorParamsStatus::kSensorAgeOutOfRange);
  p.max_sensor_age_s = std::nanf("");
  EXPECT_EQ(validate(p), SupervisorParamsStatus::kNonFinite);
  EXPECT_STREQ(to_string(SupervisorParamsStatus::kOverPressureOutOfRange),
               "over-pressure limit outside (0, 150] kPa");
}

}  // namespace
}  // namespace softjoint::joint
