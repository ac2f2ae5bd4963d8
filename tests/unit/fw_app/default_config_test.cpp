// The configuration compiled into the firmware equals what the host controller node loads from the same file.
#include <gtest/gtest.h>

#include <cstring>

#include "controller_config_file.hpp"
#include "softjoint_fw/app/default_controller_config.hpp"

namespace softjoint::fw::app {
namespace {

TEST(DefaultControllerConfig, EqualsTheHostLoadersConfigurationKeyByKey) {
  joint::ControllerConfig host;
  std::string error;
  ASSERT_TRUE(closed_loop::load_controller_config(closed_loop::controller_params_path("controller_tuned.ini"), {},
                                                  &host, &error))
      << error;
  joint::ControllerConfig fw;
  default_controller_config(&fw);
  int compared = 0;
  for (const closed_loop::ConfigKey& k : closed_loop::controller_config_keys()) {
    std::string a, b;
    ASSERT_TRUE(closed_loop::get_controller_config_value(host, k.key, &a));
    ASSERT_TRUE(closed_loop::get_controller_config_value(fw, k.key, &b));
    EXPECT_EQ(a, b) << k.key;  // formatted with %.17g: equal text is equal bits
    ++compared;
  }
  EXPECT_GT(compared, 40);
  // The file does change the defaults (the tuned input-rate weight; the default is none).
  EXPECT_NE(host.mpc_weights.input_rate_per_kPa2, joint::ControllerConfig{}.mpc_weights.input_rate_per_kPa2);
  EXPECT_GT(kDefaultConfigBuild, 0u);
  EXPECT_LE(kDefaultConfigBuild, 0xFFFFFFu);
}

}  // namespace
}  // namespace softjoint::fw::app
