// What SocketCanBus does without an open socket and with bad input: statuses, never a crash. (With a CAN bus it
// is tested in tests/integration on vcan.)
#include <gtest/gtest.h>

#include "softjoint/hal/linux/socketcan_bus.hpp"

namespace softjoint::hal {
namespace {

TEST(HalSocketCanBusOffline, ClosedBusSaysNotOpen) {
  SocketCanBus bus;
  EXPECT_FALSE(bus.is_open());
  EXPECT_EQ(bus.native_handle(), -1);
  protocol::CanFrame f;
  int64_t t = 0;
  EXPECT_EQ(bus.send(f, 0), CanStatus::kNotOpen);
  EXPECT_EQ(bus.receive(&f, &t, 0), CanStatus::kNotOpen);
  const CanFilter filter{0x10, 0x7FF};
  EXPECT_EQ(bus.set_filters(&filter, 1), CanStatus::kNotOpen);
  EXPECT_EQ(bus.state(), CanBusState::kErrorActive);
  EXPECT_EQ(bus.error_counters().error_frames, 0u);
}

TEST(HalSocketCanBusOffline, BadInterfaceNamesAreRejectedBeforeAnySocket) {
  SocketCanBus bus;
  EXPECT_EQ(bus.open(nullptr), CanStatus::kInvalidArgument);
  EXPECT_EQ(bus.open(""), CanStatus::kInvalidArgument);
  EXPECT_EQ(bus.open("a_name_much_longer_than_ifnamsiz"), CanStatus::kInvalidArgument);
  EXPECT_FALSE(bus.is_open());
}

TEST(HalSocketCanBusOffline, MissingInterfaceOrMissingCanIsAStatus) {
  SocketCanBus bus;
  const CanStatus s = bus.open("nosuchcan9");
  // kNoDevice where the kernel has CAN, kUnsupported where it has none (as on the machine this was written on).
  EXPECT_TRUE(s == CanStatus::kNoDevice || s == CanStatus::kUnsupported) << to_string(s);
  EXPECT_FALSE(bus.is_open());
}

}  // namespace
}  // namespace softjoint::hal
