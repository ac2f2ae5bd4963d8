// A short identification on the nominal plant: the identified values must be physically sensible and the
// identified 4-state model must predict a held-out angle step.
#include "sysid.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "kv_file.hpp"
#include "softjoint/model/joint_model.hpp"

namespace softjoint::sysid {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

const SysidResult& short_run() {
  static SysidResult result = [] {
    sim::PlantParams plant;
    std::string error;
    EXPECT_TRUE(sim::load_plant_params(sim::nominal_plant_params_path(), &plant, &error)) << error;
    SysidResult r;
    EXPECT_TRUE(run_sysid(short_config(plant, 7), &r)) << r.error;
    return r;
  }();
  return result;
}

model::JointParams as_joint_params(const SysidResult& r) {
  model::JointParams p;
  p.inertia_kg_m2 = r.inertia_kg_m2;
  p.damping_Nm_s_per_rad = r.damping_Nm_s_per_rad;
  p.stiffness_Nm_per_rad = r.stiffness_Nm_per_rad;
  p.alpha1_rad = r.alpha1_rad;
  p.alpha2_rad_per_kPa = r.alpha2_rad_per_kPa;
  p.alpha3_rad_per_kPa = r.alpha3_rad_per_kPa;
  p.pressure_pole_per_s = r.pressure_pole_per_s;
  p.pressure_gain_per_s = r.pressure_gain_per_s;
  return p;
}

TEST(Sysid, IdentifiedParametersArePhysicallySensible) {
  const SysidResult& r = short_run();
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_EQ(model::validate(as_joint_params(r)), model::ParamsStatus::kOk);
  // Pressure loop: a PID with integral action has unit DC gain, so b ~ a; bandwidth of a few Hz.
  EXPECT_GT(r.pressure_pole_per_s, 3.0);
  EXPECT_LT(r.pressure_pole_per_s, 60.0);
  EXPECT_NEAR(r.pressure_gain_per_s / r.pressure_pole_per_s, 1.0, 0.1);
  // Antagonistic plane: bladder 0 bends positive; slope m_i / K ~ 3e-4 m^3 / 32 N m/rad ~ 0.01 rad/kPa.
  EXPECT_GT(r.alpha2_rad_per_kPa, 0.004);
  EXPECT_LT(r.alpha2_rad_per_kPa, 0.02);
  EXPECT_LT(r.alpha3_rad_per_kPa, -0.004);
  EXPECT_GT(r.alpha3_rad_per_kPa, -0.02);
  EXPECT_GT(r.alpha2_rad_per_kPa, -r.alpha3_rad_per_kPa);  // m_0 > m_1 (the plant's deliberate asymmetry)
  EXPECT_NEAR(r.alpha1_rad / kDeg, 4.0, 5.0);                // the 10/10 psig angle is near 0 (PLANT.md)
  // Static stiffness at 10/10 psig: k_el + (m_0 p_0 + m_1 p_1)/theta_m ~ 32 N m/rad (PLANT.md range 8-55).
  EXPECT_GT(r.stiffness_Nm_per_rad, 20.0);
  EXPECT_LT(r.stiffness_Nm_per_rad, 50.0);
  // Eq. 7 settles on the plane only if K_s / (K_d a) ~ 1: the fit must have found that.
  EXPECT_NEAR(r.angle.ks_over_i / (r.angle.kd_over_i * r.pressure_pole_per_s), 1.0, 0.35);
  EXPECT_GT(r.inertia_kg_m2, 0.0);
  EXPECT_GT(r.damping_Nm_s_per_rad, 0.0);
  // Residuals.
  EXPECT_LT(r.pressure_rms_kPa, 4.0);
  EXPECT_LT(r.plane.plane_rms_rad, 4.0 * kDeg);
  EXPECT_LT(r.angle.rms_rad, 3.0 * kDeg);
  EXPECT_LT(r.stiffness_rms_rad, 1.0 * kDeg);
  // Venting is slower than filling around 10 psig (PLANT.md's asymmetry), visible in the split fits.
  EXPECT_GT(r.fill_only.a_per_s, r.vent_only.a_per_s);
}

TEST(Sysid, IdentifiedModelPredictsAHeldOutStep) {
  // Stated bound: the 4-state model, driven only by the desired pressures, follows the held-out 4 psig
  // antagonistic step (about 30 deg) within 15 % RMS of the step and 6 deg at the end (hysteresis).
  const SysidResult& r = short_run();
  EXPECT_GT(std::fabs(r.held_out.step_rad), 20.0 * kDeg);
  EXPECT_LT(r.held_out.rms_error_rad, 0.15 * std::fabs(r.held_out.step_rad));
  EXPECT_LT(std::fabs(r.held_out.final_error_rad), 6.0 * kDeg);
}

TEST(Sysid, WritesAControllerFileWithEveryJointParamsField) {
  const SysidResult& r = short_run();
  sim::PlantParams plant;
  std::string error;
  ASSERT_TRUE(sim::load_plant_params(sim::nominal_plant_params_path(), &plant, &error));
  const SysidConfig config = short_config(plant, 7);
  const std::string path = ::testing::TempDir() + "/controller_params_test.ini";
  ASSERT_TRUE(write_controller_params(path, config, r, &error)) << error;
  sim::KvMap map;
  ASSERT_TRUE(sim::parse_kv_file(path, &map, &error)) << error;
  // The eight JointParams fields and the three coefficients of the identified stiffness curve K(P_S).
  EXPECT_EQ(map.size(), 11u);
  const std::pair<const char*, double> expected[] = {
      {"inertia_kg_m2", r.inertia_kg_m2},           {"damping_Nm_s_per_rad", r.damping_Nm_s_per_rad},
      {"stiffness_Nm_per_rad", r.stiffness_Nm_per_rad}, {"alpha1_rad", r.alpha1_rad},
      {"alpha2_rad_per_kPa", r.alpha2_rad_per_kPa}, {"alpha3_rad_per_kPa", r.alpha3_rad_per_kPa},
      {"pressure_pole_per_s", r.pressure_pole_per_s}, {"pressure_gain_per_s", r.pressure_gain_per_s},
      {"stiffness_curve.k0_Nm_per_rad", r.stiffness_curve_k0_Nm_per_rad},
      {"stiffness_curve.k1_Nm_per_rad_per_kPa", r.stiffness_curve_k1_Nm_per_rad_per_kPa},
      {"stiffness_curve.k2_Nm_per_rad_per_kPa2", r.stiffness_curve_k2_Nm_per_rad_per_kPa2}};
  for (const auto& [key, value] : expected) {
    ASSERT_EQ(map.count(key), 1u) << key;
    double parsed = 0.0;
    ASSERT_TRUE(sim::parse_double(map[key].value, &parsed));
    EXPECT_NEAR(parsed, value, 1e-8 * std::fabs(value) + 1e-15) << key;
  }
  EXPECT_NE(format_report(config, r).find("held-out"), std::string::npos);
  EXPECT_FALSE(write_controller_params("/nonexistent/dir/x.ini", config, r, &error));
}

TEST(Sysid, RefusesInvalidPlantOrPid) {
  sim::PlantParams plant;
  std::string error;
  ASSERT_TRUE(sim::load_plant_params(sim::nominal_plant_params_path(), &plant, &error));
  SysidConfig c = short_config(plant, 1);
  c.pid.kp_per_kPa = -1.0;
  SysidResult r;
  EXPECT_FALSE(run_sysid(c, &r));
  EXPECT_NE(r.error.find("PID"), std::string::npos);
  c = short_config(plant, 1);
  c.plant.inertia_kg_m2 = -1.0;
  EXPECT_FALSE(run_sysid(c, &r));
}

TEST(Sysid, RigFollowsTheDesiredPressuresThroughThePidLoops) {
  sim::PlantParams plant;
  std::string error;
  ASSERT_TRUE(sim::load_plant_params(sim::nominal_plant_params_path(), &plant, &error));
  const SysidConfig c = short_config(plant, 3);
  Rig rig(plant, 3, c.pid);
  std::vector<RigSample> log;
  rig.set_desired_kPa(60.0, 30.0);
  rig.run(2.0, &log);
  ASSERT_EQ(log.size(), 2000u);
  EXPECT_NEAR(log.back().p_kPa[0], 60.0, 1.0);
  EXPECT_NEAR(log.back().p_kPa[1], 30.0, 1.0);
  EXPECT_NEAR(log.back().t_s, 2.0, 1e-9);
  rig.set_external_torque_Nm(2.0);
  rig.run(0.1, &log);
  EXPECT_DOUBLE_EQ(log.back().torque_Nm, 2.0);
  EXPECT_NEAR(rig.plant().truth().external_torque_Nm, 2.0, 1e-12);
  rig.drain(1.0, &log);
  EXPECT_LT(rig.plant().truth().pressure_Pa[0], 15e3);  // venting stalls near 0 psig, but most air is out
}

}  // namespace
}  // namespace softjoint::sysid
