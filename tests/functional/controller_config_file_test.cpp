#include "controller_config_file.hpp"

#include <gtest/gtest.h>

#include "softjoint/joint/joint_controller.hpp"

namespace softjoint::closed_loop {
namespace {

const char* kModel =
    "inertia_kg_m2 = 0.2\n"
    "damping_Nm_s_per_rad = 2.0\n"
    "stiffness_Nm_per_rad = 30.0\n"
    "alpha1_rad = 0.05\n"
    "alpha2_rad_per_kPa = 0.009\n"
    "alpha3_rad_per_kPa = -0.0085\n"
    "pressure_pole_per_s = 13.0\n"
    "pressure_gain_per_s = 13.5\n";

TEST(ControllerConfigFile, LoadsTheModelAndKeepsDefaultsElsewhere) {
  joint::ControllerConfig c;
  std::string error;
  ASSERT_TRUE(load_controller_config_text(kModel, "model", {}, &c, &error)) << error;
  EXPECT_DOUBLE_EQ(c.joint.inertia_kg_m2, 0.2);
  EXPECT_DOUBLE_EQ(c.joint.alpha3_rad_per_kPa, -0.0085);
  EXPECT_DOUBLE_EQ(c.joint.pressure_gain_per_s, 13.5);
  const joint::ControllerConfig defaults;
  EXPECT_EQ(c.mpc_weights.angle_per_rad2, defaults.mpc_weights.angle_per_rad2);
  EXPECT_EQ(c.pid.kp_per_kPa, defaults.pid.kp_per_kPa);
}

// Issue 13, defect 5: a finite double beyond float's range was narrowed to +inf (undefined behaviour), written
// back as "inf", and the file did not load again. Every float key refuses it; tiny values that would flush to 0
// are refused as well (the value would be lost).
TEST(ControllerConfigFile, FloatKeysRefuseValuesFloatCannotHold) {
  for (const ConfigKey& k : controller_config_keys()) {
    joint::ControllerConfig c;
    std::string value;
    ASSERT_TRUE(get_controller_config_value(c, k.key, &value));
    std::string error;
    if (!set_controller_config_value(&c, k.key, "1e39", &error)) {
      // Refused: doubles take it; the others are floats or integers.
      EXPECT_NE(error.find(k.key), std::string::npos) << error;
      continue;
    }
    std::string back;
    ASSERT_TRUE(get_controller_config_value(c, k.key, &back));
    joint::ControllerConfig again;
    EXPECT_TRUE(set_controller_config_value(&again, k.key, back, &error)) << k.key << " = " << back << ": " << error;
  }
  joint::ControllerConfig c;
  std::string error;
  EXPECT_FALSE(set_controller_config_value(&c, "pid.kp_per_kPa", "1e39", &error));
  EXPECT_FALSE(set_controller_config_value(&c, "pid.kp_per_kPa", "-3.5e38", &error));
  EXPECT_FALSE(set_controller_config_value(&c, "pid.kp_per_kPa", "1e-50", &error));
  // The table's range (parameter_table.cpp) bounds every key well inside float's range.
  EXPECT_FALSE(set_controller_config_value(&c, "pid.kp_per_kPa", "3.4e38", &error));
  EXPECT_EQ(error, "'pid.kp_per_kPa' = 3.4e38 is outside [0, 10] 1/kPa");
  EXPECT_TRUE(set_controller_config_value(&c, "pid.kp_per_kPa", "10", &error)) << error;
  EXPECT_TRUE(set_controller_config_value(&c, "pid.kp_per_kPa", "0", &error)) << error;
  EXPECT_FALSE(set_controller_config_value(&c, "mpc_period_ticks", "3e9", &error));
}

TEST(ControllerConfigFile, ExtraKeysAndOverridesOfEveryType) {
  const std::string text = std::string(kModel) +
                           "mpc_weight.angle_per_rad2 = 1e4\n"
                           "pid.kp_per_kPa = 0.05\n"
                           "mpc_period_ticks = 4\n"
                           "mpc.warm_start = false\n"
                           "mpc_model = paper\n"
                           "filter_model = constant_velocity\n"
                           "discretization = zoh\n";
  joint::ControllerConfig c;
  std::string error;
  ASSERT_TRUE(load_controller_config_text(text, "t", {"pid.ki_per_kPa_s=0.7", "mpc_model = equilibrium_plane"}, &c,
                                          &error))
      << error;
  EXPECT_EQ(c.mpc_weights.angle_per_rad2, 1e4);
  EXPECT_EQ(c.pid.kp_per_kPa, 0.05f);
  EXPECT_EQ(c.pid.ki_per_kPa_s, 0.7f);
  EXPECT_EQ(c.mpc_period_ticks, 4);
  EXPECT_FALSE(c.mpc_settings.warm_start);
  EXPECT_EQ(c.mpc_model, model::ModelStructure::kEquilibriumPlane);  // the override wins
  EXPECT_EQ(c.filter_model, joint::FilterModel::kConstantVelocity);
  EXPECT_EQ(c.discretization, model::Discretization::kZeroOrderHold);
}

TEST(ControllerConfigFile, ErrorsNameTheLineOrTheOverride) {
  joint::ControllerConfig c;
  c.joint.inertia_kg_m2 = 123.0;
  std::string error;
  EXPECT_FALSE(load_controller_config_text(std::string(kModel) + "bogus_key = 1\n", "f.ini", {}, &c, &error));
  EXPECT_EQ(error, "f.ini line 9: unknown key 'bogus_key'");
  EXPECT_FALSE(load_controller_config_text(std::string(kModel) + "mpc_period_ticks = 2.5\n", "f.ini", {}, &c, &error));
  EXPECT_NE(error.find("line 9"), std::string::npos);
  EXPECT_NE(error.find("integer"), std::string::npos);
  EXPECT_FALSE(load_controller_config_text(std::string(kModel) + "mpc_model = fancy\n", "f.ini", {}, &c, &error));
  EXPECT_NE(error.find("paper|equilibrium_plane"), std::string::npos);
  EXPECT_FALSE(load_controller_config_text(std::string(kModel) + "pid.kp_per_kPa = abc\n", "f.ini", {}, &c, &error));
  EXPECT_NE(error.find("line 9"), std::string::npos);
  EXPECT_FALSE(load_controller_config_text(kModel, "f.ini", {"pid.kp_per_kPa=nan"}, &c, &error));
  EXPECT_EQ(error.find("override 'pid.kp_per_kPa=nan'"), 0u);
  EXPECT_FALSE(load_controller_config_text(kModel, "f.ini", {"nokey"}, &c, &error));
  EXPECT_EQ(error.find("override 'nokey'"), 0u);
  // A syntax error from the reader carries its line too.
  EXPECT_FALSE(load_controller_config_text("inertia_kg_m2 0.2\n", "f.ini", {}, &c, &error));
  EXPECT_EQ(error.find("f.ini line 1"), 0u);
  // The model is never defaulted: a missing joint key is refused by name.
  EXPECT_FALSE(load_controller_config_text("inertia_kg_m2 = 0.2\n", "f.ini", {}, &c, &error));
  EXPECT_EQ(error, "f.ini: missing required key 'damping_Nm_s_per_rad'");
  EXPECT_EQ(c.joint.inertia_kg_m2, 123.0);  // untouched on failure
  EXPECT_FALSE(load_controller_config("/nonexistent/x.ini", {}, &c, &error));
  EXPECT_NE(error.find("cannot open"), std::string::npos);
}

TEST(ControllerConfigFile, FormatLoadsBackToTheSameConfiguration) {
  joint::ControllerConfig a;
  std::string error;
  ASSERT_TRUE(load_controller_config_text(kModel, "m", {"mpc_weight.pressure_per_kPa2=0.0123", "filter.max_step_s=0.004",
                                                        "mpc_model=paper", "stiffness.explicit_slope=true"},
                                          &a, &error))
      << error;
  const std::string text = format_controller_config(a);
  joint::ControllerConfig b;
  ASSERT_TRUE(load_controller_config_text(text, "formatted", {}, &b, &error)) << error;
  EXPECT_EQ(format_controller_config(b), text);
  for (const ConfigKey& k : controller_config_keys()) {
    std::string va, vb;
    ASSERT_TRUE(get_controller_config_value(a, k.key, &va));
    ASSERT_TRUE(get_controller_config_value(b, k.key, &vb));
    EXPECT_EQ(va, vb) << k.key;
  }
  std::string v;
  EXPECT_FALSE(get_controller_config_value(a, "nope", &v));
  EXPECT_TRUE(b.explicit_stiffness_slope);
  EXPECT_EQ(b.mpc_weights.pressure_per_kPa2, 0.0123);
}

TEST(ControllerConfigFile, ConfigErrorsNameTheKeyTheValueAndTheLimit) {
  joint::ControllerConfig c;
  c.supervisor.max_sensor_age_s = 0.25f;
  EXPECT_EQ(describe_config_error(c, joint::ConfigError::kSupervisor),
            "supervisor parameters invalid: supervisor.max_sensor_age_s = 0.25 s is outside (0, 0.005] s "
            "(the firmware's compiled limit)");
  c = joint::ControllerConfig{};
  c.mpc_limits.pressure_max_kPa = 200.0;
  EXPECT_EQ(describe_config_error(c, joint::ConfigError::kLimits),
            "a limit exceeds the firmware's compiled limits: mpc_limit.pressure_max_kPa = 200 kPa is outside "
            "[0, 138] kPa (the firmware's compiled limit)");
  // Nothing single to blame: the error's own text.
  EXPECT_EQ(describe_config_error(joint::ControllerConfig{}, joint::ConfigError::kPid), "PID parameters invalid");
}

// The loader's keys are the table's: every table parameter that fills a ControllerConfig field, with its unit,
// and nothing else (the node's own parameters are the bus's).
TEST(ControllerConfigFile, KeysAreTheParameterTables) {
  std::size_t fields = 0;
  for (std::size_t i = 0; i < joint::parameter_count(); ++i) fields += joint::parameters()[i].fills_config() ? 1u : 0u;
  EXPECT_EQ(controller_config_keys().size(), fields);
  for (const ConfigKey& k : controller_config_keys()) {
    const joint::ParameterDef* p = joint::find_parameter(k.key.c_str());
    ASSERT_NE(p, nullptr) << k.key;
    EXPECT_EQ(k.required, p->required) << k.key;
  }
  joint::ControllerConfig c;
  std::string error;
  EXPECT_FALSE(set_controller_config_value(&c, "node_id", "3", &error));
  EXPECT_NE(error.find("node's own parameter"), std::string::npos) << error;
  EXPECT_FALSE(set_controller_config_value(&c, "mpc_limit.theta_max", "1.3", &error));
  EXPECT_NE(error.find("'mpc_limit.theta_max_rad'"), std::string::npos) << error;
  EXPECT_FALSE(set_controller_config_value(&c, "mpc_limit.theta_max_rad", "75 deg", &error));
  EXPECT_NE(error.find("the unit is in the key"), std::string::npos) << error;
}

// --check reports every bad line, not the first one only.
TEST(ControllerConfigFile, CheckNamesEveryBadLine) {
  const auto problems = check_controller_config_text(
      std::string(kModel) + "pid.kp_per_kPa = 100\nbogus = 1\noffset_free = true\nmpc.max_iterations = 2.5\n", "f.ini",
      true);
  ASSERT_EQ(problems.size(), 3u);
  EXPECT_EQ(problems[0], "f.ini line 9: 'pid.kp_per_kPa' = 100 is outside [0, 10] 1/kPa");
  EXPECT_EQ(problems[1], "f.ini line 10: unknown key 'bogus'");
  EXPECT_EQ(problems[2], "f.ini line 12: 'mpc.max_iterations' needs an integer, got '2.5'");
  EXPECT_TRUE(check_controller_config_text(kModel, "m", true).empty());
  EXPECT_EQ(check_controller_config_text("offset_free = true\n", "o", true).size(), 8u);  // the model's keys
  EXPECT_TRUE(check_controller_config_text("offset_free = true\n", "o", false).empty());
}

TEST(ControllerConfigFile, KeyTableHasTheEightRequiredModelKeys) {
  int required = 0;
  for (const ConfigKey& k : controller_config_keys()) required += k.required ? 1 : 0;
  EXPECT_EQ(required, 8);
  joint::ControllerConfig c;
  std::string error;
  EXPECT_FALSE(set_controller_config_value(&c, "mpc.warm_start", "maybe", &error));
  EXPECT_TRUE(set_controller_config_value(&c, "mpc.warm_start", "0", &error));
  EXPECT_FALSE(c.mpc_settings.warm_start);
}

TEST(ControllerConfigFile, ShippedFilesLoadAndConfigureTheController) {
  for (const char* name : {"controller_identified.ini", "controller_tuned.ini"}) {
    joint::ControllerConfig c;
    std::string error;
    ASSERT_TRUE(load_controller_config(controller_params_path(name), {}, &c, &error)) << error;
    EXPECT_GT(c.joint.inertia_kg_m2, 0.0);
    joint::JointController controller;
    EXPECT_EQ(controller.configure(c), joint::ConfigError::kOk) << name;
  }
}

}  // namespace
}  // namespace softjoint::closed_loop
