// Error-frame decoding on synthetic frames built with the kernel's own constants (linux/can/error.h), so it is
// tested on machines whose kernel has no CAN at all.
#include "softjoint/hal/linux/socketcan_error.hpp"

#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>

namespace softjoint::hal {
namespace {

struct ErrFrame {
  uint32_t id = CAN_ERR_FLAG;
  uint8_t data[8] = {};
  uint8_t len = CAN_ERR_DLC;
};

SocketCanErrorReport decode(const ErrFrame& f) { return decode_socketcan_error(f.id, f.data, f.len); }

TEST(HalSocketCanError, NonErrorAndShortFramesAreNotReports) {
  ErrFrame f;
  f.id = 0x123;  // a data frame
  EXPECT_FALSE(decode(f).valid);
  f.id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  f.len = 7;
  EXPECT_FALSE(decode(f).valid);
  EXPECT_FALSE(decode_socketcan_error(CAN_ERR_FLAG | CAN_ERR_BUSOFF, nullptr, 8).valid);
}

TEST(HalSocketCanError, BusOffWinsOverOtherBits) {
  ErrFrame f;
  f.id |= CAN_ERR_BUSOFF | CAN_ERR_CRTL;
  f.data[1] = CAN_ERR_CRTL_TX_PASSIVE;
  const auto r = decode(f);
  ASSERT_TRUE(r.valid);
  ASSERT_TRUE(r.has_state);
  EXPECT_EQ(r.state, CanBusState::kBusOff);
}

TEST(HalSocketCanError, RestartMeansErrorActive) {
  ErrFrame f;
  f.id |= CAN_ERR_RESTARTED;
  const auto r = decode(f);
  ASSERT_TRUE(r.has_state);
  EXPECT_EQ(r.state, CanBusState::kErrorActive);
}

TEST(HalSocketCanError, ControllerBitsGivePassiveWarningActive) {
  ErrFrame f;
  f.id |= CAN_ERR_CRTL;
  f.data[1] = CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_WARNING;
  EXPECT_EQ(decode(f).state, CanBusState::kErrorPassive);
  f.data[1] = CAN_ERR_CRTL_TX_PASSIVE;
  EXPECT_EQ(decode(f).state, CanBusState::kErrorPassive);
  f.data[1] = CAN_ERR_CRTL_RX_WARNING;
  EXPECT_EQ(decode(f).state, CanBusState::kErrorWarning);
  f.data[1] = CAN_ERR_CRTL_TX_WARNING;
  EXPECT_EQ(decode(f).state, CanBusState::kErrorWarning);
  f.data[1] = CAN_ERR_CRTL_ACTIVE;
  EXPECT_EQ(decode(f).state, CanBusState::kErrorActive);
  EXPECT_TRUE(decode(f).has_state);
}

TEST(HalSocketCanError, ControllerByteIsIgnoredWithoutTheCrtlClass) {
  ErrFrame f;
  f.id |= CAN_ERR_PROT;  // a protocol violation report: data[1] is not the controller byte
  f.data[1] = CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_RX_OVERFLOW;
  const auto r = decode(f);
  EXPECT_TRUE(r.valid);
  EXPECT_FALSE(r.has_state);
  EXPECT_FALSE(r.overflow);
}

TEST(HalSocketCanError, CountersComeFromBytes6And7) {
  ErrFrame f;
  f.id |= CAN_ERR_CNT;
  f.data[6] = 130;
  f.data[7] = 7;
  const auto r = decode(f);
  ASSERT_TRUE(r.has_counters);
  EXPECT_EQ(r.tx_error_count, 130);
  EXPECT_EQ(r.rx_error_count, 7);
  EXPECT_FALSE(r.has_state);
  f.id = CAN_ERR_FLAG;
  EXPECT_FALSE(decode(f).has_counters);
}

TEST(HalSocketCanError, OverflowFromEitherDirection) {
  ErrFrame f;
  f.id |= CAN_ERR_CRTL;
  f.data[1] = CAN_ERR_CRTL_RX_OVERFLOW;
  EXPECT_TRUE(decode(f).overflow);
  f.data[1] = CAN_ERR_CRTL_TX_OVERFLOW;
  EXPECT_TRUE(decode(f).overflow);
  f.data[1] = CAN_ERR_CRTL_RX_WARNING;
  EXPECT_FALSE(decode(f).overflow);
}

TEST(HalSocketCanError, ApplyTracksStateCountersAndBusOffTransitions) {
  CanBusState state = CanBusState::kErrorActive;
  CanErrorCounters counters;
  ErrFrame warn;
  warn.id |= CAN_ERR_CRTL | CAN_ERR_CNT;
  warn.data[1] = CAN_ERR_CRTL_TX_WARNING;
  warn.data[6] = 100;
  apply_socketcan_error(decode(warn), &state, &counters);
  EXPECT_EQ(state, CanBusState::kErrorWarning);
  EXPECT_EQ(counters.tx_error_count, 100);
  EXPECT_EQ(counters.error_frames, 1u);
  EXPECT_EQ(counters.bus_off_events, 0u);

  ErrFrame off;
  off.id |= CAN_ERR_BUSOFF;
  apply_socketcan_error(decode(off), &state, &counters);
  apply_socketcan_error(decode(off), &state, &counters);  // repeated report: still one transition
  EXPECT_EQ(state, CanBusState::kBusOff);
  EXPECT_EQ(counters.bus_off_events, 1u);
  EXPECT_EQ(counters.error_frames, 3u);
  EXPECT_EQ(counters.tx_error_count, 100);  // no CAN_ERR_CNT: the last value stays

  ErrFrame restarted;
  restarted.id |= CAN_ERR_RESTARTED;
  apply_socketcan_error(decode(restarted), &state, &counters);
  EXPECT_EQ(state, CanBusState::kErrorActive);
  apply_socketcan_error(decode(off), &state, &counters);
  EXPECT_EQ(counters.bus_off_events, 2u);

  ErrFrame overflow;
  overflow.id |= CAN_ERR_CRTL;
  overflow.data[1] = CAN_ERR_CRTL_RX_OVERFLOW;
  apply_socketcan_error(decode(overflow), &state, &counters);
  EXPECT_EQ(counters.rx_overflows, 1u);
  EXPECT_EQ(state, CanBusState::kBusOff);  // an overflow report says nothing about the state
}

TEST(HalSocketCanError, ApplyIgnoresInvalidReportsAndNullOutputs) {
  CanBusState state = CanBusState::kErrorPassive;
  CanErrorCounters counters;
  apply_socketcan_error(SocketCanErrorReport{}, &state, &counters);
  EXPECT_EQ(state, CanBusState::kErrorPassive);
  EXPECT_EQ(counters.error_frames, 0u);
  ErrFrame off;
  off.id |= CAN_ERR_BUSOFF;
  apply_socketcan_error(decode(off), nullptr, &counters);
  apply_socketcan_error(decode(off), &state, nullptr);
  EXPECT_EQ(counters.error_frames, 0u);
  EXPECT_EQ(state, CanBusState::kErrorPassive);
}

}  // namespace
}  // namespace softjoint::hal
