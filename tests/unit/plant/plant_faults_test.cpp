// Every fault must change something a consumer can observe, only while it is active.
#include <gtest/gtest.h>

#include <cmath>

#include "plant.hpp"
#include "plant_test_util.hpp"

namespace softjoint::sim {
namespace {

using test::ideal_sensors;
using test::kPsi_Pa;
using test::nominal;

Plant plant_with(const FaultEvent& fault, const PlantParams& p) {
  Plant plant(p, 5);
  std::string error;
  EXPECT_TRUE(plant.add_fault(fault, &error)) << error;
  return plant;
}

TEST(PlantFaults, StuckValveFillsDespiteAClosedCommand) {
  const PlantParams p = nominal();
  Plant plant = plant_with({FaultType::kValveStuck, 0, 0.1, 0.3, 0.8}, p);
  plant.advance(0.1);
  EXPECT_LT(plant.truth().pressure_Pa[0], 100.0);
  plant.advance(0.3);
  EXPECT_GT(plant.truth().pressure_Pa[0], 30e3);
  EXPECT_DOUBLE_EQ(plant.truth().mass_flow_in_kg_per_s[1], 0.0);  // the other valve stays closed
  EXPECT_NEAR(plant.truth().spool[1], 0.0, 1e-9);
  const double after = plant.truth().pressure_Pa[0];
  plant.advance(0.2);  // released: spool returns to centre, the pressure stays (minus the small leak)
  EXPECT_NEAR(plant.truth().pressure_Pa[0], after, 0.1 * after);
}

TEST(PlantFaults, LeakingValveAndBurstBladderLosePressure) {
  const PlantParams p = nominal({"initial_pressure_0_Pa=100000"});
  Plant healthy(p, 5);
  Plant leaking = plant_with({FaultType::kValveLeak, 0, 0.0, 10.0, 0.2}, p);
  healthy.advance(0.5);
  leaking.advance(0.5);
  EXPECT_LT(leaking.truth().air_mass_kg[0], 0.95 * healthy.truth().air_mass_kg[0]);
  EXPECT_GT(leaking.truth().mass_flow_out_kg_per_s[0], 5.0 * healthy.truth().mass_flow_out_kg_per_s[0]);
  // Burst: full fill command cannot build pressure.
  Plant burst = plant_with({FaultType::kBurstBladder, 1, 0.0, 10.0, 5.0}, p);
  Plant normal(p, 5);
  burst.set_valve_commands(0.0f, 1.0f);
  normal.set_valve_commands(0.0f, 1.0f);
  burst.advance(1.0);
  normal.advance(1.0);
  EXPECT_GT(normal.truth().pressure_Pa[1], 120e3);
  EXPECT_LT(burst.truth().pressure_Pa[1], 15e3);
}

TEST(PlantFaults, SupplyDropLimitsTheReachablePressure) {
  const PlantParams p = nominal();
  Plant plant = plant_with({FaultType::kSupplyDrop, 0, 0.0, 10.0, 15 * kPsi_Pa}, p);
  plant.set_valve_commands(1.0f, 1.0f);
  plant.advance(2.0);
  EXPECT_NEAR(plant.truth().supply_pressure_Pa, 10 * kPsi_Pa, 1.0);
  EXPECT_LT(plant.truth().pressure_Pa[0], 10 * kPsi_Pa);
  EXPECT_GT(plant.truth().pressure_Pa[0], 8 * kPsi_Pa);
}

TEST(PlantFaults, ExternalTorquePulseMovesTheJointOnlyWhileActive) {
  const PlantParams p = nominal();
  Plant plant = plant_with({FaultType::kExternalTorquePulse, 0, 0.5, 0.5, 3.0}, p);
  plant.advance(0.5);
  const double before = plant.truth().theta_rad;
  plant.advance(0.4);
  EXPECT_GT(plant.truth().theta_rad - before, 0.05);
  EXPECT_NEAR(plant.truth().external_torque_Nm, 3.0, 1e-12);
  plant.advance(0.2);
  EXPECT_NEAR(plant.truth().external_torque_Nm, 0.0, 1e-12);
}

TEST(PlantFaults, SensorDropoutHoldsTheValueAndClearsTheValidFlag) {
  const PlantParams p = nominal();
  Plant plant = plant_with({FaultType::kSensorDropout, 0, 0.2, 0.2, 0.0}, p);
  plant.set_valve_commands(1.0f, 0.0f);
  plant.advance(0.21);
  const float held = plant.sample().pressure_kPa[0];
  EXPECT_FALSE(plant.sample().pressure_valid[0]);
  EXPECT_TRUE(plant.sample().pressure_valid[1]);
  plant.advance(0.1);
  EXPECT_FALSE(plant.sample().pressure_valid[0]);
  EXPECT_EQ(plant.sample().pressure_kPa[0], held);
  plant.advance(0.1);
  EXPECT_TRUE(plant.sample().pressure_valid[0]);
  EXPECT_GT(plant.sample().pressure_kPa[0], held + 10.0f);
}

TEST(PlantFaults, FrozenSensorStaysValidButStopsChanging) {
  const PlantParams p = nominal();
  Plant plant = plant_with({FaultType::kSensorFreeze, kSensorGyro, 0.05, 0.3, 0.0}, p);
  plant.set_valve_commands(1.0f, -1.0f);
  plant.advance(0.06);
  const float frozen = plant.sample().imu.gyro_z_rad_per_s;
  const double rate_at_freeze = plant.truth().thetadot_rad_per_s;
  plant.advance(0.2);
  EXPECT_TRUE(plant.sample().gyro_valid);
  EXPECT_EQ(plant.sample().imu.gyro_z_rad_per_s, frozen);
  EXPECT_GT(std::fabs(plant.truth().thetadot_rad_per_s - rate_at_freeze), 0.1);
  plant.advance(0.2);
  EXPECT_NE(plant.sample().imu.gyro_z_rad_per_s, frozen);
}

TEST(PlantFaults, DriftGrowsLinearlyAndNaNIsReported) {
  const PlantParams p = nominal(ideal_sensors());
  Plant drift = plant_with({FaultType::kSensorDrift, 1, 0.0, 10.0, 2000.0}, p);  // 2 kPa/s
  drift.advance(2.0);
  EXPECT_NEAR(drift.sample().pressure_kPa[1], 4.0, 0.1);
  EXPECT_NEAR(drift.sample().pressure_kPa[0], 0.0, 0.1);
  Plant accel_drift = plant_with({FaultType::kSensorDrift, kSensorAccel, 0.0, 10.0, 0.5}, p);
  Plant twin(p, 5);
  accel_drift.advance(1.0);
  twin.advance(1.0);
  EXPECT_NEAR(accel_drift.sample().imu.accel_x_m_per_s2 - twin.sample().imu.accel_x_m_per_s2, 0.5, 0.01);
  EXPECT_NEAR(accel_drift.sample().imu.accel_y_m_per_s2 - twin.sample().imu.accel_y_m_per_s2, 0.5, 0.01);
  Plant nan = plant_with({FaultType::kSensorNaN, kSensorAccel, 0.1, 0.1, 0.0}, p);
  nan.advance(0.15);
  EXPECT_TRUE(std::isnan(nan.sample().imu.accel_x_m_per_s2));
  EXPECT_TRUE(std::isnan(nan.sample().imu.accel_y_m_per_s2));
  EXPECT_FALSE(std::isnan(nan.sample().imu.gyro_z_rad_per_s));
  nan.advance(0.1);
  EXPECT_FALSE(std::isnan(nan.sample().imu.accel_x_m_per_s2));
}

TEST(PlantFaults, GyroBiasStepShiftsTheGyroReading) {
  const PlantParams p = nominal(ideal_sensors());
  Plant plant = plant_with({FaultType::kGyroBiasStep, 0, 0.1, 0.2, 0.05}, p);
  Plant twin(p, 5);
  auto diff = [&] { return plant.sample().imu.gyro_z_rad_per_s - twin.sample().imu.gyro_z_rad_per_s; };
  plant.advance(0.05);
  twin.advance(0.05);
  EXPECT_NEAR(diff(), 0.0, 1e-6);
  plant.advance(0.1);
  twin.advance(0.1);
  EXPECT_NEAR(diff(), 0.05, 1e-3);
  EXPECT_NEAR(plant.truth().gyro_bias_rad_per_s, 0.05, 1e-9);
  plant.advance(0.2);
  twin.advance(0.2);
  EXPECT_NEAR(diff(), 0.0, 1e-6);
}

TEST(PlantFaults, ParseAndValidate) {
  FaultEvent f;
  std::string error;
  ASSERT_TRUE(parse_fault("valve_stuck 1 2.0 1.5 -0.4", &f, &error)) << error;
  EXPECT_EQ(f.type, FaultType::kValveStuck);
  EXPECT_EQ(f.channel, 1);
  EXPECT_DOUBLE_EQ(f.start_s, 2.0);
  EXPECT_DOUBLE_EQ(f.duration_s, 1.5);
  EXPECT_DOUBLE_EQ(f.magnitude, -0.4);
  EXPECT_TRUE(f.active_at(2.0));
  EXPECT_FALSE(f.active_at(3.5));
  ASSERT_TRUE(parse_fault("external_torque_pulse 0 1 0.1 5", &f, &error));
  EXPECT_STREQ(to_string(f.type), "external_torque_pulse");
  EXPECT_FALSE(parse_fault("valve_stuck 2 0 1 0", &f, &error));   // no valve 2
  EXPECT_FALSE(parse_fault("valve_stuck 0 0 1 1.5", &f, &error)); // spool beyond its bore
  EXPECT_FALSE(parse_fault("sensor_nan 4 0 1 0", &f, &error));
  EXPECT_FALSE(parse_fault("sensor_nan 0 0 0 0", &f, &error));    // zero duration
  EXPECT_FALSE(parse_fault("meteor_strike 0 0 1 0", &f, &error));
  EXPECT_FALSE(parse_fault("valve_leak 0 0 1", &f, &error));
  EXPECT_FALSE(parse_fault("valve_leak 0.5 0 1 1", &f, &error));
  Plant plant(nominal(), 1);
  EXPECT_FALSE(plant.add_fault({FaultType::kValveLeak, 0, 0.0, 1.0, -1.0}, &error));
}

}  // namespace
}  // namespace softjoint::sim
