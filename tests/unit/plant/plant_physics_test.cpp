// The physics checks of PLANT.md. Static checks hold the bladder pressures with the plant's ideal pressure
// source (Plant::set_ideal_pressure), so they test the joint and not some pressure loop.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "plant.hpp"
#include "plant_checks.hpp"
#include "plant_test_util.hpp"

namespace softjoint::sim {
namespace {

using test::join;
using test::kDeg;
using test::kPsi_Pa;
using test::nominal;
using test::no_hysteresis;

TEST(PlantPhysics, PneumaticTorqueAndVolumeSlopeAreTiedByVirtualWork) {
  const PlantParams p = nominal();
  Plant plant(p, 0);
  const double m0 = p.arm_factor_0 * p.swept_volume_m3_per_rad;
  const double m1 = p.arm_factor_1 * p.swept_volume_m3_per_rad;
  const double tm = p.volume_curvature_rad;
  for (double th : {-1.2, -0.3, 0.0, 0.4, 1.1}) {
    const double expected = m0 * 90e3 * (1.0 - th / tm) - m1 * 40e3 * (1.0 + th / tm);
    EXPECT_NEAR(plant.pneumatic_torque_Nm(th, 90e3, 40e3), expected, 1e-9);
    for (int i = 0; i < 2; ++i) {
      const double h = 1e-6;
      const double numeric = (plant.bladder_volume_m3(i, th + h, 5e4) - plant.bladder_volume_m3(i, th - h, 5e4)) / (2 * h);
      EXPECT_NEAR(plant.bladder_dvolume_m3_per_rad(i, th), numeric, 1e-10);
    }
  }
  // Peak torque at 20 psig in bladder 0 alone, theta = 0: PLANT.md says about 40 N m.
  EXPECT_NEAR(plant.pneumatic_torque_Nm(0.0, 20 * kPsi_Pa, 0.0), 40.0, 5.0);
}

TEST(PlantPhysics, MassIsConservedWithValvesClosedWhileTheJointMoves) {
  // n = 1 (isothermal): P V / (R T) is the air mass and must stay constant with no flow.
  const PlantParams p =
      nominal({"valve_leak_fraction=0", "polytropic_index=1.0", "initial_pressure_0_Pa=70000", "initial_pressure_1_Pa=50000"});
  Plant plant(p, 3);
  const double rt = p.gas_constant_J_per_kg_K * p.gas_temperature_K;
  const PlantTruth start = plant.truth();
  double min_theta = 1e9, max_theta = -1e9;
  for (int k = 0; k < 3000; ++k) {
    plant.set_external_torque_Nm(15.0 * std::sin(2.0 * M_PI * 1.0 * k * 1e-3));
    plant.advance(1e-3);
    const PlantTruth t = plant.truth();
    min_theta = std::min(min_theta, t.theta_rad);
    max_theta = std::max(max_theta, t.theta_rad);
    for (int i = 0; i < 2; ++i) {
      const double mass = (t.pressure_Pa[i] + p.atmospheric_pressure_Pa) * t.volume_m3[i] / rt;
      ASSERT_NEAR(mass / start.air_mass_kg[i], 1.0, 1e-7) << "bladder " << i << " at k=" << k;
      ASSERT_DOUBLE_EQ(t.air_mass_kg[i], start.air_mass_kg[i]);
    }
  }
  EXPECT_GT(max_theta - min_theta, 20.0 * kDeg) << "the joint must actually move for this test to mean anything";
}

TEST(PlantPhysics, SealedPolytropicBladderKeepsPVToTheN) {
  const PlantParams p = nominal({"valve_leak_fraction=0", "initial_pressure_0_Pa=70000", "initial_pressure_1_Pa=50000"});
  Plant plant(p, 3);
  auto invariant = [&](const PlantTruth& t, int i) {
    return (t.pressure_Pa[i] + p.atmospheric_pressure_Pa) * std::pow(t.volume_m3[i], p.polytropic_index);
  };
  const PlantTruth start = plant.truth();
  for (int k = 0; k < 2000; ++k) {
    plant.set_external_torque_Nm(k < 1000 ? 12.0 : -12.0);
    plant.advance(1e-3);
  }
  const PlantTruth end = plant.truth();
  EXPECT_GT(std::fabs(end.theta_rad - start.theta_rad), 2.0 * kDeg);
  EXPECT_GT(std::fabs(end.pressure_Pa[0] - start.pressure_Pa[0]), 1000.0);  // volume change moved the pressure
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(invariant(end, i) / invariant(start, i), 1.0, 1e-7);
}

TEST(PlantPhysics, MassBookkeepingMatchesTheGasLawWhileFillingAndVenting) {
  const PlantParams p = nominal({"polytropic_index=1.0"});
  Plant plant(p, 4);
  const double rt = p.gas_constant_J_per_kg_K * p.gas_temperature_K;
  for (int k = 0; k < 1500; ++k) {
    plant.set_valve_commands(k < 700 ? 1.0f : -0.6f, k < 300 ? 0.5f : 0.0f);
    plant.advance(1e-3);
  }
  const PlantTruth t = plant.truth();
  EXPECT_GT(t.pressure_Pa[0], 10e3);
  for (int i = 0; i < 2; ++i) {
    const double gas_law = (t.pressure_Pa[i] + p.atmospheric_pressure_Pa) * t.volume_m3[i] / rt;
    EXPECT_NEAR(t.air_mass_kg[i] / gas_law, 1.0, 1e-6) << i;
  }
}

// Pressure change over 20 ms from `start_Pa` with the valve fully open in one direction.
double pressure_change_Pa(double start_Pa, float command) {
  const PlantParams p = nominal({"initial_pressure_0_Pa=" + std::to_string(start_Pa),
                                 "initial_pressure_1_Pa=" + std::to_string(start_Pa)});
  Plant plant(p, 5);
  plant.set_valve_commands(command, command);
  plant.advance(0.02);
  return plant.truth().pressure_Pa[0] - start_Pa;
}

TEST(PlantPhysics, FillIsSubsonicAndSlowNearFullPressureVentingStallsNearZero) {
  // Near 20 psig the supply is only 5 psi above the bladder: filling is subsonic, venting (to 0 psig) is fast.
  const double fill_full = pressure_change_Pa(19.0 * kPsi_Pa, 1.0f);
  const double vent_full = -pressure_change_Pa(19.0 * kPsi_Pa, -1.0f);
  EXPECT_GT(fill_full, 0.0);
  EXPECT_GT(vent_full, 1.3 * fill_full);
  // Near 0 psig the exhaust has almost no pressure drop: venting stalls, filling from 25 psig is choked.
  const double fill_empty = pressure_change_Pa(1.0 * kPsi_Pa, 1.0f);
  const double vent_empty = -pressure_change_Pa(1.0 * kPsi_Pa, -1.0f);
  EXPECT_GT(vent_empty, 0.0);
  EXPECT_GT(fill_empty, 3.0 * vent_empty);
  EXPECT_GT(fill_empty, 1.5 * fill_full);
}

TEST(PlantPhysics, TwentyTwoPsigGivesAboutPlus63DegWithinTheHysteresisBand) {
  const PlantParams p = nominal();
  const double p0 = 20 * kPsi_Pa, p1 = 2 * kPsi_Pa;
  const double from_below = settled_angle_rad(p, p0, p1, -10.0);
  const double from_above = settled_angle_rad(p, p0, p1, 10.0);
  const double band_lo = static_equilibrium_rad(p, p0, p1, +1.0);
  const double band_hi = static_equilibrium_rad(p, p0, p1, -1.0);
  EXPECT_GE(from_below, band_lo - 0.1 * kDeg);
  EXPECT_LE(from_above, band_hi + 0.1 * kDeg);
  EXPECT_LT(from_below, from_above);  // hysteresis: the approach direction matters
  // PLANT.md's "about +63 deg" comes from its closed form without k_3 and gravity (65 deg); with them the
  // band is about 56-61 deg. Accept the band's centre within 6 deg of 63, each edge within 8.
  EXPECT_NEAR(0.5 * (from_below + from_above) / kDeg, 63.0, 6.0);
  EXPECT_NEAR(from_below / kDeg, 63.0, 8.0);
  EXPECT_NEAR(from_above / kDeg, 63.0, 8.0);
}

TEST(PlantPhysics, TenTenPsigGivesAboutZeroDeg) {
  const PlantParams p = nominal();
  const double pr = 10 * kPsi_Pa;
  const double from_below = settled_angle_rad(p, pr, pr, -30.0);
  const double from_above = settled_angle_rad(p, pr, pr, 30.0);
  EXPECT_GE(from_below, static_equilibrium_rad(p, pr, pr, +1.0) - 0.1 * kDeg);
  EXPECT_LE(from_above, static_equilibrium_rad(p, pr, pr, -1.0) + 0.1 * kDeg);
  // The arms differ by 10 % (deliberate asymmetry) and theta_off = 2 deg: the centre of the band is ~4 deg.
  EXPECT_NEAR(from_below / kDeg, 0.0, 8.0);
  EXPECT_NEAR(from_above / kDeg, 0.0, 8.0);
  EXPECT_NEAR(0.5 * (from_below + from_above) / kDeg, 0.0, 6.0);
}

TEST(PlantPhysics, NaturalFrequencyIsThreeToSixHzAcrossTheWorkspace) {
  // Hysteresis off: its pre-yield stiffness T_h / theta_y (~230 N m/rad) rings at ~12 Hz once z is inside
  // the loop; the 3-6 Hz of PLANT.md is the large-motion (elastic + pneumatic) stiffness.
  const PlantParams p = nominal(no_hysteresis());
  const double f_mid = ringing_frequency_Hz(p, 10 * kPsi_Pa, 10.0);
  const double f_high = ringing_frequency_Hz(p, 20 * kPsi_Pa, 15.0);
  EXPECT_GE(f_mid, 3.0);
  EXPECT_LE(f_mid, 6.0);
  EXPECT_GE(f_high, 3.0);
  EXPECT_LE(f_high, 6.0);
  EXPECT_GT(f_high, f_mid);  // more pressure, stiffer, faster
}

TEST(PlantPhysics, StaticStiffnessSpansRoughly8To55NmPerRad) {
  const PlantParams p = nominal(no_hysteresis());
  const double k_low = static_stiffness_Nm_per_rad(p, 0.0, 1.0);
  const double k_high = static_stiffness_Nm_per_rad(p, 20 * kPsi_Pa, 1.0);
  EXPECT_NEAR(k_low, 8.0, 2.5);  // k_el minus the small inverted-pendulum term, plus k_3 near theta_off
  EXPECT_NEAR(k_high, 55.0, 8.0);
  EXPECT_GT(k_high / k_low, 3.0);
}

TEST(PlantPhysics, HysteresisLoopIsAFewDegreesWide) {
  // Quasi-static torque sweep 0 -> +10 -> -10 -> 0 N m over 8 s at 10/10 psig; loop width at zero torque.
  const PlantParams p = nominal();
  const double pr = 10 * kPsi_Pa;
  const double width_rad = hysteresis_loop_width_rad(p, pr, 10.0, 8.0);
  ASSERT_TRUE(std::isfinite(width_rad));
  const double width_deg = width_rad / kDeg;
  // Expected about 2 T_h / K = 2 (1 + 7e-6 * 138e3) / ~32 = ~7 deg.
  EXPECT_GT(width_deg, 2.0);
  EXPECT_LT(width_deg, 10.0);
  const PlantParams no_h = nominal(no_hysteresis());
  Plant elastic(no_h, 1);
  elastic.set_ideal_pressure(0, pr);
  elastic.set_ideal_pressure(1, pr);
  elastic.set_external_torque_Nm(5.0);
  elastic.advance(3.0);
  elastic.set_external_torque_Nm(0.0);
  elastic.advance(3.0);
  const double elastic_return = elastic.truth().theta_rad;
  Plant elastic2(no_h, 1);
  elastic2.set_ideal_pressure(0, pr);
  elastic2.set_ideal_pressure(1, pr);
  elastic2.set_external_torque_Nm(-5.0);
  elastic2.advance(3.0);
  elastic2.set_external_torque_Nm(0.0);
  elastic2.advance(3.0);
  EXPECT_NEAR((elastic_return - elastic2.truth().theta_rad) / kDeg, 0.0, 0.05);  // no loop without Bouc-Wen
}

TEST(PlantPhysics, EndStopHoldsAtEightyDegrees) {
  const PlantParams p = nominal();
  // Quasi-static: pressure and external torque ramp up over 3 s, so the link meets the stop slowly. (Slammed
  // into it at full speed, the 500 N m/rad stop lets the link about 10 deg past 80: it is a spring.)
  for (double sign : {1.0, -1.0}) {
    Plant plant(p, 1);
    const int push = sign > 0 ? 0 : 1;
    plant.set_ideal_pressure(1 - push, 0.0);
    double extreme = 0.0;
    for (int k = 0; k < 4000; ++k) {
      const double ramp = std::min(1.0, (k + 1) / 3000.0);
      plant.set_ideal_pressure(push, 20 * kPsi_Pa * ramp);
      plant.set_external_torque_Nm(sign * 25.0 * ramp);
      plant.advance(1e-3);
      extreme = std::max(extreme, sign * plant.truth().theta_rad);
    }
    const PlantTruth t = plant.truth();
    // Into the stop by (net torque) / 500 N m/rad: a few degrees at most, never through it.
    EXPECT_GT(sign * t.theta_rad, 79.0 * kDeg);
    EXPECT_LT(extreme, 84.0 * kDeg);
    EXPECT_NEAR(t.thetadot_rad_per_s, 0.0, 1e-3);
    EXPECT_GT(sign * t.end_stop_torque_Nm, 5.0);
  }
}

TEST(PlantPhysics, SameSeedSameRunDifferentSeedDifferentNoise) {
  const PlantParams p = nominal();
  auto run = [&](uint64_t seed, std::vector<float>* out) {
    Plant plant(p, seed);
    FaultEvent pulse{FaultType::kExternalTorquePulse, 0, 0.3, 0.1, 5.0};
    std::string error;
    EXPECT_TRUE(plant.add_fault(pulse, &error));
    for (int k = 0; k < 800; ++k) {
      plant.set_valve_commands(static_cast<float>(std::sin(k * 0.01)), 0.3f);
      plant.advance(1e-3);
      const PlantSensors s = plant.sample();
      out->insert(out->end(), {s.pressure_kPa[0], s.pressure_kPa[1], s.imu.gyro_z_rad_per_s, s.imu.accel_x_m_per_s2,
                               s.imu.accel_y_m_per_s2, static_cast<float>(plant.truth().theta_rad)});
    }
  };
  std::vector<float> a, b, c;
  run(42, &a);
  run(42, &b);
  run(43, &c);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << i;  // bit-identical
  size_t differ = 0;
  for (size_t i = 0; i < a.size(); ++i) differ += a[i] != c[i] ? 1u : 0u;
  EXPECT_GT(differ, a.size() / 2);
}

TEST(PlantPhysics, AdvanceSplitsIntoSubstepsConsistently) {
  // One advance(0.01) equals ten advance(0.001): the substep is fixed by the parameter file, not the caller.
  const PlantParams p = nominal();
  Plant one(p, 9), ten(p, 9);
  one.set_valve_commands(0.8f, -0.2f);
  ten.set_valve_commands(0.8f, -0.2f);
  one.advance(0.01);
  for (int k = 0; k < 10; ++k) ten.advance(0.001);
  EXPECT_NEAR(one.truth().pressure_Pa[0], ten.truth().pressure_Pa[0], 1e-6);
  EXPECT_NEAR(one.truth().theta_rad, ten.truth().theta_rad, 1e-12);
  EXPECT_NEAR(one.time_s(), 0.01, 1e-12);
  one.advance(-1.0);  // refused
  EXPECT_NEAR(one.time_s(), 0.01, 1e-12);
}

TEST(PlantPhysics, SpoolIsASecondOrderLagBoundedByItsBore) {
  const PlantParams p = nominal();
  Plant plant(p, 1);
  plant.set_valve_commands(1.0f, -1.0f);
  plant.advance(0.002);  // 2 ms << 1/80 Hz: the spool has barely moved
  EXPECT_LT(plant.truth().spool[0], 0.4);
  EXPECT_GT(plant.truth().spool[0], 0.0);
  double max_spool = 0.0;
  for (int k = 0; k < 50; ++k) {
    plant.advance(1e-3);
    max_spool = std::max(max_spool, plant.truth().spool[0]);
  }
  EXPECT_LE(max_spool, 1.0);
  EXPECT_NEAR(plant.truth().spool[0], 1.0, 1e-3);
  EXPECT_NEAR(plant.truth().spool[1], -1.0, 1e-3);
  plant.set_valve_commands(NAN, 5.0f);  // NaN closes, out of range clamps
  plant.advance(0.1);
  EXPECT_NEAR(plant.truth().spool[0], 0.0, 1e-3);
  EXPECT_NEAR(plant.truth().spool[1], 1.0, 1e-3);
}

TEST(PlantPhysics, GravityIsAnInvertedPendulumAtThetaZeroUp) {
  // No pressure, no spring: the link falls away from upright, in the direction it leans.
  const PlantParams p = nominal(join(no_hysteresis(), {"elastic_stiffness_Nm_per_rad=0", "cubic_stiffness_Nm_per_rad3=0",
                                                       "initial_angle_rad=0.1", "elastic_offset_rad=0"}));
  Plant plant(p, 1);
  const double mgl = p.link_mass_kg * p.gravity_m_per_s2 * p.link_com_distance_m;
  EXPECT_NEAR(plant.truth().thetaddot_rad_per_s2, mgl * std::sin(0.1) / p.inertia_kg_m2, 1e-6);
}

}  // namespace
}  // namespace softjoint::sim

namespace softjoint::sim {
namespace {

TEST(PlantPhysics, IdealPressureHoldsExactlyAndHandsBackConsistently) {
  const PlantParams p = test::nominal({"polytropic_index=1.0", "valve_leak_fraction=0"});
  Plant plant(p, 2);
  plant.set_ideal_pressure(0, 80e3);
  plant.set_valve_commands(-1.0f, 0.0f);  // the valve cannot move a held pressure
  plant.advance(0.5);
  EXPECT_DOUBLE_EQ(plant.truth().pressure_Pa[0], 80e3);
  plant.set_valve_commands(0.0f, 0.0f);
  plant.advance(0.1);
  plant.clear_ideal_pressure(0);
  // The bookkeeping restarts from the air now in the bladder ...
  const double rt = p.gas_constant_J_per_kg_K * p.gas_temperature_K;
  PlantTruth t = plant.truth();
  EXPECT_NEAR(t.air_mass_kg[0], (t.pressure_Pa[0] + p.atmospheric_pressure_Pa) * t.volume_m3[0] / rt, 1e-12);
  // ... and the bladder is a gas volume again: filling raises the pressure, the mass stays consistent.
  plant.set_valve_commands(1.0f, 0.0f);
  plant.advance(0.1);
  t = plant.truth();
  EXPECT_GT(t.pressure_Pa[0], 85e3);
  EXPECT_NEAR(t.air_mass_kg[0] / ((t.pressure_Pa[0] + p.atmospheric_pressure_Pa) * t.volume_m3[0] / rt), 1.0, 1e-6);
  EXPECT_NEAR(plant.time_s(), 0.7, 1e-9);
  EXPECT_DOUBLE_EQ(plant.params().polytropic_index, 1.0);
}

}  // namespace
}  // namespace softjoint::sim
