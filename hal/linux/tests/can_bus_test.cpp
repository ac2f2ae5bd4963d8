// The header-only parts of hal/can_bus.hpp and hal/clock.hpp: names, filter matching, frame validation,
// ManualClock.
#include <gtest/gtest.h>

#include <cstring>
#include <set>
#include <string>

#include "softjoint/hal/can_bus.hpp"
#include "softjoint/hal/clock.hpp"

namespace softjoint::hal {
namespace {

TEST(HalCanBus, EveryStatusHasItsOwnName) {
  std::set<std::string> names;
  for (int s = 0; s <= static_cast<int>(CanStatus::kUnsupported); ++s) {
    const char* name = to_string(static_cast<CanStatus>(s));
    ASSERT_NE(name, nullptr);
    EXPECT_STRNE(name, "unknown");
    names.insert(name);
  }
  EXPECT_EQ(names.size(), static_cast<size_t>(CanStatus::kUnsupported) + 1);
  EXPECT_STREQ(to_string(CanStatus::kOk), "ok");
  EXPECT_STREQ(to_string(static_cast<CanStatus>(200)), "unknown");
}

TEST(HalCanBus, EveryBusStateHasItsOwnName) {
  EXPECT_STREQ(to_string(CanBusState::kErrorActive), "error-active");
  EXPECT_STREQ(to_string(CanBusState::kErrorWarning), "error-warning");
  EXPECT_STREQ(to_string(CanBusState::kErrorPassive), "error-passive");
  EXPECT_STREQ(to_string(CanBusState::kBusOff), "bus-off");
  EXPECT_STREQ(to_string(static_cast<CanBusState>(9)), "unknown");
}

TEST(HalCanBus, FilterComparesOnlyTheMaskedBits) {
  const CanFilter node3_any_command{3u << 5, 0x7E0};  // node << 5 | command: match node 3
  EXPECT_TRUE(can_filter_accepts(node3_any_command, (3u << 5) | 0));
  EXPECT_TRUE(can_filter_accepts(node3_any_command, (3u << 5) | 31));
  EXPECT_FALSE(can_filter_accepts(node3_any_command, (4u << 5) | 0));
  EXPECT_FALSE(can_filter_accepts(node3_any_command, (2u << 5) | 31));
  const CanFilter exact{0x123, 0x7FF};
  EXPECT_TRUE(can_filter_accepts(exact, 0x123));
  EXPECT_FALSE(can_filter_accepts(exact, 0x122));
  const CanFilter all{0x555, 0};
  EXPECT_TRUE(can_filter_accepts(all, 0x000));
  EXPECT_TRUE(can_filter_accepts(all, 0x7FF));
}

TEST(HalCanBus, ValidateRejectsExtendedIdsAndLongPayloads) {
  protocol::CanFrame f;
  f.id = 0x7FF;
  f.dlc = 8;
  EXPECT_EQ(validate_can_frame(f), CanStatus::kOk);
  f.id = 0x800;
  EXPECT_EQ(validate_can_frame(f), CanStatus::kInvalidArgument);
  f.id = 0x100;
  f.dlc = 9;
  EXPECT_EQ(validate_can_frame(f), CanStatus::kInvalidArgument);
  f.dlc = 0;
  EXPECT_EQ(validate_can_frame(f), CanStatus::kOk);
}

TEST(HalClock, ManualClockMovesOnlyForwardAndOnlyWhenTold) {
  ManualClock clock(1000);
  const Clock& as_clock = clock;
  EXPECT_EQ(as_clock.now_ns(), 1000);
  clock.advance_ns(250);
  EXPECT_EQ(as_clock.now_ns(), 1250);
  clock.advance_ns(-500);
  EXPECT_EQ(as_clock.now_ns(), 1250);
}

}  // namespace
}  // namespace softjoint::hal
