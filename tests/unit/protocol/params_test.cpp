// The parameter table and its checks.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "softjoint/protocol/params.hpp"

namespace sp = softjoint::protocol;

TEST(ProtocolParams, TableIsConsistent) {
  std::set<uint16_t> ids;
  std::set<std::string> names;
  for (const sp::ParamInfo& info : sp::kParamTable) {
    EXPECT_TRUE(ids.insert(info.id).second) << info.id;
    EXPECT_TRUE(names.insert(info.name).second) << info.name;
    EXPECT_LE(info.min, info.max) << info.name;
    EXPECT_EQ(sp::check_param_value(info, info.default_value), sp::ParamStatus::kOk) << info.name;
    EXPECT_EQ(sp::find_param(info.id), &info);
    EXPECT_EQ(sp::find_param(info.name), &info);
  }
  EXPECT_EQ(ids.size(), sp::kParamCount);
}

TEST(ProtocolParams, LookupByIdAndName) {
  const sp::ParamInfo* node = sp::find_param(sp::param_id::kNodeId);
  ASSERT_NE(node, nullptr);
  EXPECT_STREQ(node->name, "node_id");
  EXPECT_EQ(node->type, sp::ParamType::kUint32);
  EXPECT_EQ(node->max, static_cast<float>(sp::kNodeMax));  // the parameter cannot name a reserved-id node
  EXPECT_EQ(sp::find_param(uint16_t{0}), nullptr);
  EXPECT_EQ(sp::find_param(uint16_t{65535}), nullptr);
  EXPECT_EQ(sp::find_param("nope"), nullptr);
  EXPECT_EQ(sp::find_param(static_cast<const char*>(nullptr)), nullptr);
  const sp::ParamInfo* timeout = sp::find_param("command_timeout_s");
  ASSERT_NE(timeout, nullptr);
  EXPECT_STREQ(timeout->unit, "s");
}

TEST(ProtocolParams, ValueChecks) {
  const sp::ParamInfo& node = *sp::find_param(sp::param_id::kNodeId);
  EXPECT_EQ(sp::check_param_value(node, 12.0f), sp::ParamStatus::kOk);
  EXPECT_EQ(sp::check_param_value(node, 12.5f), sp::ParamStatus::kNotInteger);
  EXPECT_EQ(sp::check_param_value(node, 0.0f), sp::ParamStatus::kOutOfRange);
  EXPECT_EQ(sp::check_param_value(node, 56.0f), sp::ParamStatus::kOutOfRange);
  EXPECT_EQ(sp::check_param_value(node, NAN), sp::ParamStatus::kOutOfRange);
  const sp::ParamInfo& pmax = *sp::find_param(sp::param_id::kPressureMaxKPa);
  EXPECT_EQ(sp::check_param_value(pmax, 120.5f), sp::ParamStatus::kOk);
  EXPECT_EQ(sp::check_param_value(pmax, 139.0f), sp::ParamStatus::kOutOfRange);  // can't be raised from the bus
  EXPECT_EQ(sp::check_param_value(pmax, INFINITY), sp::ParamStatus::kOutOfRange);
}

TEST(ProtocolParams, SetRules) {
  const sp::ParamInfo& gain = *sp::find_param(sp::param_id::kPidKp);
  EXPECT_EQ(sp::check_param_set(gain, 5.0f, false), sp::ParamStatus::kOk);
  EXPECT_EQ(sp::check_param_set(gain, 5.0f, true), sp::ParamStatus::kBusyArmed);
  EXPECT_EQ(sp::check_param_set(gain, -1.0f, false), sp::ParamStatus::kOutOfRange);
  const sp::ParamInfo& build = *sp::find_param(sp::param_id::kFirmwareBuild);
  EXPECT_TRUE(build.read_only);
  EXPECT_EQ(sp::check_param_set(build, 1.0f, false), sp::ParamStatus::kReadOnly);
}
