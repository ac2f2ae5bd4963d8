// The one parameter table (joint/parameter_table.hpp): consistent, its checks, and ControllerConfig{} = its defaults.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "softjoint/joint/firmware_limits.hpp"
#include "softjoint/joint/joint_node.hpp"
#include "softjoint/joint/parameter_table.hpp"
#include "softjoint/protocol/protocol_constants.hpp"

namespace sj = softjoint::joint;
namespace sp = softjoint::protocol;

namespace {
const sj::ParameterDef& param(const char* name) {
  const sj::ParameterDef* p = sj::find_parameter(name);
  EXPECT_NE(p, nullptr) << name;
  return *p;
}
}  // namespace

TEST(ParameterTable, IsConsistent) {
  std::set<uint16_t> ids;
  std::set<std::string> names;
  ASSERT_GT(sj::parameter_count(), 90u);
  for (std::size_t i = 0; i < sj::parameter_count(); ++i) {
    const sj::ParameterDef& p = sj::parameters()[i];
    EXPECT_TRUE(ids.insert(p.bus_id).second) << p.bus_id;
    EXPECT_GT(p.bus_id, 0) << p.name;
    EXPECT_TRUE(names.insert(p.name).second) << p.name;
    EXPECT_LE(p.min, p.max) << p.name;
    EXPECT_EQ(sj::check_parameter_value(p, p.default_value), sp::ParamStatus::kOk) << p.name;
    EXPECT_EQ(sj::find_parameter(p.bus_id), &p);
    EXPECT_EQ(sj::find_parameter(p.name), &p);
    // A field lies inside ControllerConfig; the node's own parameters name none.
    if (p.fills_config()) {
      EXPECT_LE(p.offset + p.field_bytes, sizeof(sj::ControllerConfig)) << p.name;
      EXPECT_GT(p.field_bytes, 0) << p.name;
    } else {
      EXPECT_EQ(p.offset, 0) << p.name;
      EXPECT_EQ(p.field_bytes, 0) << p.name;
    }
    if (p.kind == sj::FieldKind::kEnum) {
      EXPECT_EQ(p.min, 0.0) << p.name;
      EXPECT_EQ(p.max, p.enum_count - 1.0) << p.name;
    }
    // Integers travel as float32: exact below 2^24.
    if (p.type != sj::ParamType::kFloat32) {
      EXPECT_LE(std::fabs(p.max), 16777216.0) << p.name;
    }
  }
}

TEST(ParameterTable, DefaultsAreControllerConfig) {
  const sj::ControllerConfig c;
  for (std::size_t i = 0; i < sj::parameter_count(); ++i) {
    const sj::ParameterDef& p = sj::parameters()[i];
    if (p.fills_config()) {
      EXPECT_EQ(p.get(c), p.default_value) << p.name;
    }
  }
  // Spot checks against the values that ship (controller_tuned.ini's), so a wrong column cannot hide.
  EXPECT_EQ(c.pid.kp_per_kPa, 0.05f);
  EXPECT_EQ(c.mpc_weights.angle_per_rad2, 5.0e3);
  EXPECT_EQ(c.mpc_limits.pressure_step_max_kPa, 4.0);
  EXPECT_EQ(c.mpc_limits.theta_max_rad, 1.309);
  EXPECT_EQ(c.filter_model, sj::FilterModel::kEquilibriumPlane);
  EXPECT_EQ(c.joint.inertia_kg_m2, 0.0743891156);
  EXPECT_EQ(c.supervisor.monitor.frozen_samples, 20);
  // The node's own parameters are JointNodeSettings{}'s.
  const sj::JointNodeSettings s;
  EXPECT_EQ(param("node_id").default_value, s.node_id);
  EXPECT_EQ(param("telemetry_rate_hz").default_value, s.telemetry_rate_hz);
}

TEST(ParameterTable, SetAndGetReachTheirField) {
  for (std::size_t i = 0; i < sj::parameter_count(); ++i) {
    const sj::ParameterDef& p = sj::parameters()[i];
    if (!p.fills_config()) continue;
    sj::ControllerConfig c;
    // A value in range other than the default (the other end of the range): only this field changes.
    const double v = p.default_value == p.max ? p.min : p.max;
    p.set(&c, v);
    const double back = p.get(c);
    if (p.kind == sj::FieldKind::kFloat) {
      EXPECT_EQ(back, static_cast<double>(static_cast<float>(v))) << p.name;
    } else {
      EXPECT_EQ(back, v) << p.name;
    }
    for (std::size_t j = 0; j < sj::parameter_count(); ++j) {
      const sj::ParameterDef& q = sj::parameters()[j];
      if (j != i && q.fills_config()) {
        EXPECT_EQ(q.get(c), q.default_value) << p.name << " changed " << q.name;
      }
    }
  }
}

TEST(ParameterTable, LookupByIdAndName) {
  EXPECT_EQ(sj::find_parameter(uint16_t{1}), &param("node_id"));
  EXPECT_EQ(param("node_id").max, static_cast<double>(sp::kNodeMax));  // cannot name a reserved-id node
  EXPECT_EQ(sj::find_parameter(uint16_t{0}), nullptr);
  EXPECT_EQ(sj::find_parameter(uint16_t{65535}), nullptr);
  EXPECT_EQ(sj::find_parameter("nope"), nullptr);
  EXPECT_EQ(sj::find_parameter(static_cast<const char*>(nullptr)), nullptr);
  // The ids of protocol 1.1's parameters keep their fields.
  EXPECT_STREQ(sj::find_parameter(uint16_t{3})->name, "supervisor.command_timeout_s");
  EXPECT_STREQ(sj::find_parameter(uint16_t{11})->name, "mpc_weight.velocity_per_rad2_s2");
  EXPECT_STREQ(sj::find_parameter(uint16_t{30})->name, "pid.kp_per_kPa");
  EXPECT_STREQ(sj::find_parameter(uint16_t{30})->unit, "1/kPa");
  EXPECT_STREQ(sj::find_parameter(uint16_t{40})->name, "stiffness.slope_kPa_per_rad");
  EXPECT_STREQ(sj::find_parameter(uint16_t{50})->name, "firmware_build");
}

TEST(ParameterTable, ValueChecks) {
  const sj::ParameterDef& node = param("node_id");
  EXPECT_EQ(sj::check_parameter_value(node, 12.0), sp::ParamStatus::kOk);
  EXPECT_EQ(sj::check_parameter_value(node, 12.5), sp::ParamStatus::kNotInteger);
  EXPECT_EQ(sj::check_parameter_value(node, 0.0), sp::ParamStatus::kOutOfRange);
  EXPECT_EQ(sj::check_parameter_value(node, 56.0), sp::ParamStatus::kOutOfRange);
  EXPECT_EQ(sj::check_parameter_value(node, NAN), sp::ParamStatus::kOutOfRange);
  const sj::ParameterDef& pmax = param("mpc_limit.pressure_max_kPa");
  EXPECT_EQ(sj::check_parameter_value(pmax, 120.5), sp::ParamStatus::kOk);
  EXPECT_EQ(sj::check_parameter_value(pmax, 139.0), sp::ParamStatus::kOutOfRange);  // can't be raised from the bus
  EXPECT_EQ(sj::check_parameter_value(pmax, INFINITY), sp::ParamStatus::kOutOfRange);
  EXPECT_EQ(sj::check_parameter_value(param("offset_free"), 0.5), sp::ParamStatus::kNotInteger);
  EXPECT_EQ(sj::check_parameter_value(param("filter_model"), 3.0), sp::ParamStatus::kOutOfRange);
}

TEST(ParameterTable, SetRules) {
  const sj::ParameterDef& gain = param("pid.kp_per_kPa");
  EXPECT_EQ(sj::check_parameter_set(gain, 0.1, false), sp::ParamStatus::kOk);
  EXPECT_EQ(sj::check_parameter_set(gain, 0.1, true), sp::ParamStatus::kBusyArmed);
  EXPECT_EQ(sj::check_parameter_set(gain, -1.0, false), sp::ParamStatus::kOutOfRange);
  const sj::ParameterDef& build = param("firmware_build");
  EXPECT_TRUE(build.read_only);
  EXPECT_FALSE(build.persisted);
  EXPECT_EQ(sj::check_parameter_set(build, 1.0, false), sp::ParamStatus::kReadOnly);
}

// Bounds that are firmware limits are compiled from firmware_limits.hpp: the bus cannot raise them.
TEST(ParameterTable, FirmwareLimitsBoundTheirParameters) {
  using L = sj::FirmwareLimits;
  EXPECT_EQ(param("mpc_limit.pressure_max_kPa").max, static_cast<double>(L::kMaxPressure_kPa));
  EXPECT_EQ(param("stiffness.pressure_max_kPa").max, static_cast<double>(L::kMaxPressure_kPa));
  EXPECT_EQ(param("mpc_limit.theta_max_rad").max, static_cast<double>(L::kMaxAbsAngle_rad));
  EXPECT_EQ(param("mpc_limit.theta_min_rad").min, -static_cast<double>(L::kMaxAbsAngle_rad));
  EXPECT_EQ(param("supervisor.command_timeout_s").max, static_cast<double>(L::kMaxCommandTimeout_s));
  EXPECT_EQ(param("supervisor.max_sensor_age_s").max, static_cast<double>(L::kMaxSensorAge_s));
  EXPECT_EQ(param("supervisor.over_pressure_kPa").max, static_cast<double>(L::kOverPressure_kPa));
  EXPECT_EQ(param("monitor.leak_window_s").max, static_cast<double>(L::kMaxMonitorWindow_s));
  EXPECT_EQ(param("monitor.frozen_samples").max, static_cast<double>(L::kMaxFrozenSamples));
  EXPECT_EQ(param("monitor.gyro_bias_max_rad_per_s").max, static_cast<double>(L::kMaxGyroBiasBound_rad_per_s));
  EXPECT_EQ(param("monitor.leak_command").max, static_cast<double>(L::kMaxLeakCommand));
}

TEST(ParameterTable, HashFollowsTheDefaults) {
  const uint32_t h = sj::default_configuration_hash();
  EXPECT_LT(h, 1u << 24);  // firmware_build's range
  EXPECT_EQ(h, sj::default_configuration_hash());
  EXPECT_NE(h, 0u);
}
