#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "plant.hpp"
#include "plant_test_util.hpp"
#include "softjoint/estimation/imu_sample.hpp"

namespace softjoint::sim {
namespace {

using test::ideal_sensors;
using test::join;
using test::kDeg;
using test::nominal;

struct Stats {
  double mean;
  double sd;
};
Stats stats(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return {m, std::sqrt(s / static_cast<double>(v.size() - 1))};
}

TEST(PlantSensors, PressureNoiseSdAndPerSensorOffsetSd) {
  const PlantParams p = nominal();
  // Noise: 3000 samples of one sensor at a held pressure.
  Plant plant(p, 11);
  plant.set_ideal_pressure(0, 50e3);
  plant.set_ideal_pressure(1, 50e3);
  plant.advance(0.01);  // the sample taken at construction still saw 0 kPa
  std::vector<double> readings;
  for (int k = 0; k < 3000; ++k) {
    plant.advance(1e-3);
    readings.push_back(plant.sample().pressure_kPa[0]);
  }
  const Stats noise = stats(readings);
  EXPECT_NEAR(noise.sd, 0.1, 0.03);  // sigma 0.1 kPa (quantisation adds lsb^2/12 = 0.015^2)
  // Offsets: the mean error of sensor 0 across seeds has the offset's SD of 1 kPa.
  std::vector<double> offsets;
  for (uint64_t seed = 100; seed < 160; ++seed) {
    Plant q(p, seed);
    q.set_ideal_pressure(0, 50e3);
    q.advance(0.01);
    offsets.push_back(static_cast<double>(q.sample().pressure_kPa[0]) - 50.0);
  }
  const Stats offset = stats(offsets);
  EXPECT_NEAR(offset.mean, 0.0, 0.45);
  EXPECT_GT(offset.sd, 0.65);
  EXPECT_LT(offset.sd, 1.4);
}

TEST(PlantSensors, PressureIsQuantisedOnTheAdcGridAndDelayedOneMillisecond) {
  const PlantParams p = nominal(ideal_sensors());
  Plant plant(p, 1);
  plant.set_ideal_pressure(0, 40e3);
  plant.advance(0.01);
  const double lsb_kPa = (p.pressure_range_max_Pa - p.pressure_range_min_Pa) / 4095.0 * 1e-3;
  const double code = (static_cast<double>(plant.sample().pressure_kPa[0]) - p.pressure_range_min_Pa * 1e-3) / lsb_kPa;
  EXPECT_NEAR(code, std::round(code), 1e-2);
  EXPECT_NEAR(plant.sample().pressure_kPa[0], 40.0, lsb_kPa);
  // Step the pressure; the sensor shows it only after pressure_delay_s.
  plant.set_ideal_pressure(0, 80e3);
  plant.advance(0.0005);
  EXPECT_NEAR(plant.sample().pressure_kPa[0], 40.0, lsb_kPa);
  plant.advance(0.0005);
  plant.advance(0.0005);
  EXPECT_NEAR(plant.sample().pressure_kPa[0], 40.0, lsb_kPa);  // measured at 10.0 ms, visible 11.0 ms
  plant.advance(0.0005);
  plant.advance(0.0001);
  EXPECT_NEAR(plant.sample().pressure_kPa[0], 80.0, lsb_kPa);
  EXPECT_NEAR(plant.sample().time_s, plant.time_s() - p.pressure_delay_s, 2e-4);
  EXPECT_TRUE(plant.sample().pressure_valid[0]);
  // The sensor saturates at the top of its range.
  plant.set_ideal_pressure(0, 300e3);
  plant.advance(0.01);
  EXPECT_NEAR(plant.sample().pressure_kPa[0], p.pressure_range_max_Pa * 1e-3, 1e-3);
}

TEST(PlantSensors, AccelerometerFollowsTheSharedAxisConventionAtRest) {
  const PlantParams p = nominal(join(ideal_sensors(), {"imu_delay_s=0"}));
  for (double theta_deg : {-60.0, -20.0, 0.0, 35.0, 70.0}) {
    // Hold the joint still at theta with the end stops moved there (a convenient clamp).
    const double th = theta_deg * kDeg;
    PlantParams q = p;
    q.initial_angle_rad = th;
    q.joint_limit_min_rad = th - 1e-9;
    q.joint_limit_max_rad = th + 1e-9;
    q.end_stop_stiffness_Nm_per_rad = 1e5;
    q.end_stop_damping_Nm_s_per_rad = 50;
    q.substep_s = 1e-5;
    Plant plant(q, 1);
    plant.advance(0.2);
    const PlantSensors s = plant.sample();
    const double g = p.gravity_m_per_s2;
    EXPECT_NEAR(s.imu.accel_x_m_per_s2, -g * std::sin(th), 0.02) << theta_deg;
    EXPECT_NEAR(s.imu.accel_y_m_per_s2, g * std::cos(th), 0.02) << theta_deg;
    EXPECT_NEAR(estimation::accel_angle_rad(s.imu.accel_x_m_per_s2, s.imu.accel_y_m_per_s2), th, 0.005) << theta_deg;
    EXPECT_NEAR(s.imu.gyro_z_rad_per_s, 0.0, 1e-3);
  }
}

TEST(PlantSensors, MovingLinkAddsTangentialAndCentripetalTerms) {
  const PlantParams p = nominal(join(ideal_sensors(), {"imu_delay_s=0"}));
  Plant plant(p, 1);
  plant.set_valve_commands(1.0f, -1.0f);
  double worst_x = 0.0, worst_y = 0.0, max_centripetal = 0.0, max_tangential = 0.0;
  for (int k = 0; k < 400; ++k) {
    plant.advance(1e-3);
    const PlantTruth t = plant.truth();
    const PlantSensors s = plant.sample();
    const double g = p.gravity_m_per_s2;
    const double r = p.imu_radius_m;
    const double fx = -g * std::sin(t.theta_rad) + r * t.thetaddot_rad_per_s2;
    const double fy = g * std::cos(t.theta_rad) - r * t.thetadot_rad_per_s * t.thetadot_rad_per_s;
    worst_x = std::max(worst_x, std::fabs(static_cast<double>(s.imu.accel_x_m_per_s2) - fx));
    worst_y = std::max(worst_y, std::fabs(static_cast<double>(s.imu.accel_y_m_per_s2) - fy));
    EXPECT_NEAR(s.imu.gyro_z_rad_per_s, t.thetadot_rad_per_s, p.gyro_lsb_rad_per_s);
    max_centripetal = std::max(max_centripetal, r * t.thetadot_rad_per_s * t.thetadot_rad_per_s);
    max_tangential = std::max(max_tangential, std::fabs(r * t.thetaddot_rad_per_s2));
  }
  EXPECT_LT(worst_x, 2e-3);
  EXPECT_LT(worst_y, 2e-3);
  EXPECT_GT(max_centripetal, 0.5);  // the test moved the link hard enough for both terms to matter
  EXPECT_GT(max_tangential, 1.0);
}

TEST(PlantSensors, GyroNoiseAndBiasStatistics) {
  // The error is the reading minus that of a noise- and bias-free twin (the joint settles a little at the
  // start; sensors do not feed back into the dynamics, so the twin moves identically).
  const PlantParams p = nominal({"gyro_bias_walk_rad_per_s_sqrt_s=0"});
  const PlantParams clean = nominal(join(ideal_sensors(), {"gyro_bias_walk_rad_per_s_sqrt_s=0"}));
  Plant plant(p, 21);
  Plant twin(clean, 21);
  std::vector<double> gyro, fx;
  for (int k = 0; k < 3000; ++k) {
    plant.advance(1e-3);
    twin.advance(1e-3);
    gyro.push_back(static_cast<double>(plant.sample().imu.gyro_z_rad_per_s - twin.sample().imu.gyro_z_rad_per_s));
    fx.push_back(static_cast<double>(plant.sample().imu.accel_x_m_per_s2 - twin.sample().imu.accel_x_m_per_s2));
  }
  const Stats g = stats(gyro);
  const double expected_sd = p.gyro_noise_density_rad_per_s_sqrtHz * std::sqrt(1.0 / p.sensor_period_s);
  EXPECT_NEAR(g.sd, expected_sd, 0.15 * expected_sd);
  EXPECT_NEAR(g.mean, plant.truth().gyro_bias_rad_per_s, 4.0 * expected_sd / std::sqrt(3000.0) + 1e-4);
  const Stats a = stats(fx);
  EXPECT_LT(std::fabs(a.mean), 4.0 * p.accel_bias_sd_m_per_s2);  // a fixed bias of the drawn size
  const double expected_a = p.accel_noise_density_m_per_s2_sqrtHz * std::sqrt(1.0 / p.sensor_period_s);
  EXPECT_NEAR(a.sd, expected_a, 0.2 * expected_a);
  // The initial bias is drawn with gyro_bias_sd across seeds.
  std::vector<double> biases;
  for (uint64_t seed = 1; seed < 61; ++seed) biases.push_back(Plant(p, seed).truth().gyro_bias_rad_per_s);
  const Stats b = stats(biases);
  EXPECT_GT(b.sd, 0.6 * p.gyro_bias_sd_rad_per_s);
  EXPECT_LT(b.sd, 1.4 * p.gyro_bias_sd_rad_per_s);
}

TEST(PlantSensors, GyroBiasRandomWalks) {
  const PlantParams p = nominal({"gyro_bias_walk_rad_per_s_sqrt_s=1e-3"});
  std::vector<double> changes;
  for (uint64_t seed = 1; seed < 31; ++seed) {
    Plant plant(p, seed);
    const double b0 = plant.truth().gyro_bias_rad_per_s;
    plant.advance(4.0);
    changes.push_back(plant.truth().gyro_bias_rad_per_s - b0);
  }
  const Stats s = stats(changes);
  EXPECT_NEAR(s.sd, 1e-3 * std::sqrt(4.0), 0.9e-3);  // sigma sqrt(t)
}

TEST(PlantSensors, NothingIsPublishedBeforeTheFirstDelayElapses) {
  const PlantParams p = nominal();
  Plant plant(p, 1);
  EXPECT_FALSE(plant.sample().pressure_valid[0]);
  EXPECT_FALSE(plant.sample().gyro_valid);
  plant.advance(p.pressure_delay_s + 1e-4);
  EXPECT_TRUE(plant.sample().pressure_valid[0]);
  EXPECT_TRUE(plant.sample().accel_valid);
}

}  // namespace
}  // namespace softjoint::sim
