// The configuration compiled into the firmware is ControllerConfig{}, the parameter table's defaults: it equals what
// the host controller node loads from the shipped parameter file, key by key, and the record holds every persisted
// parameter.
#include <gtest/gtest.h>

#include <string>

#include "controller_config_file.hpp"
#include "kv_file.hpp"
#include "softjoint/joint/parameter_table.hpp"
#include "softjoint_fw/app/board_port.hpp"

namespace softjoint::fw::app {
namespace {

TEST(DefaultControllerConfig, IsTheShippedParameterFileKeyByKey) {
  joint::ControllerConfig host;
  std::string error;
  const std::string path = closed_loop::controller_params_path("controller_tuned.ini");
  ASSERT_TRUE(closed_loop::load_controller_config(path, {}, &host, &error)) << error;
  const joint::ControllerConfig fw;  // what app_main.cpp boots with
  int compared = 0;
  for (std::size_t i = 0; i < joint::parameter_count(); ++i) {
    const joint::ParameterDef& p = joint::parameters()[i];
    if (!p.fills_config()) continue;
    EXPECT_EQ(p.get(host), p.get(fw)) << p.name;
    ++compared;
  }
  EXPECT_GT(compared, 90);
  // And every key the file sets is a table parameter whose default is the file's value (the file records how
  // the values were found; it cannot hold another value silently).
  sim::KvMap entries;
  ASSERT_TRUE(sim::parse_kv_file(path, &entries, &error)) << error;
  EXPECT_GT(entries.size(), 20u);
  for (const auto& [key, entry] : entries) {
    const joint::ParameterDef* p = joint::find_parameter(key.c_str());
    ASSERT_NE(p, nullptr) << key;
    joint::ControllerConfig one = fw;
    ASSERT_TRUE(closed_loop::set_controller_config_value(&one, key, entry.value, &error)) << error;
    EXPECT_EQ(p->get(one), p->default_value) << key << " line " << entry.line;
  }
}

// tools/sysid writes the identified model; the table's model defaults are its values.
TEST(DefaultControllerConfig, ModelIsTheIdentifiedOne) {
  sim::KvMap entries;
  std::string error;
  ASSERT_TRUE(sim::parse_kv_file(closed_loop::controller_params_path("controller_identified.ini"), &entries, &error))
      << error;
  int model_keys = 0;
  for (const auto& [key, entry] : entries) {
    const joint::ParameterDef* p = joint::find_parameter(key.c_str());
    ASSERT_NE(p, nullptr) << key;
    if (!p->required) continue;
    joint::ControllerConfig one;
    ASSERT_TRUE(closed_loop::set_controller_config_value(&one, key, entry.value, &error)) << error;
    EXPECT_EQ(p->get(one), p->default_value) << key;
    ++model_keys;
  }
  EXPECT_EQ(model_keys, 8);
}

TEST(DefaultControllerConfig, EveryWritableParameterIsPersistedAndTheRecordHoldsThemAllChanged) {
  std::size_t writable = 0;
  for (std::size_t i = 0; i < joint::parameter_count(); ++i) {
    const joint::ParameterDef& p = joint::parameters()[i];
    EXPECT_EQ(p.persisted, !p.read_only) << p.bus_id;
    writable += p.read_only ? 0u : 1u;
  }
  EXPECT_EQ(joint::persisted_parameter_count(), writable);
  EXPECT_GT(writable, 90u);
  EXPECT_LE(joint::persisted_parameter_count(), static_cast<std::size_t>(ParameterRecord::kCapacity));
}

}  // namespace
}  // namespace softjoint::fw::app
