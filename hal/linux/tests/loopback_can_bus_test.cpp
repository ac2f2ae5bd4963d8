// LoopbackCanBus: delivery between nodes, own frames, filters, queue overflow, injected error states,
// timestamps from the network's clock, waiting receivers, bad input.
#include "softjoint/hal/linux/loopback_can_bus.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <thread>

namespace softjoint::hal {
namespace {

protocol::CanFrame make_frame(uint32_t id, uint8_t dlc, uint8_t first_byte) {
  protocol::CanFrame f;
  f.id = id;
  f.dlc = dlc;
  for (int i = 0; i < protocol::kMaxClassicCanPayload; ++i) f.data[i] = static_cast<uint8_t>(first_byte + i);
  return f;
}

class HalLoopbackCanBus : public ::testing::Test {
 protected:
  ManualClock clock_{5000};
  LoopbackCanNetwork network_{clock_};
};

TEST_F(HalLoopbackCanBus, OtherNodesReceiveWhatOneSends) {
  LoopbackCanBus a(network_), b(network_), c(network_);
  EXPECT_EQ(network_.node_count(), 3u);
  ASSERT_EQ(a.send(make_frame(0x123, 3, 0xA0), 0), CanStatus::kOk);
  for (LoopbackCanBus* rx : {&b, &c}) {
    protocol::CanFrame f;
    int64_t t = -1;
    ASSERT_EQ(rx->receive(&f, &t, 0), CanStatus::kOk);
    EXPECT_EQ(f.id, 0x123u);
    EXPECT_EQ(f.dlc, 3);
    EXPECT_EQ(f.data[0], 0xA0);
    EXPECT_EQ(f.data[2], 0xA2);
    EXPECT_EQ(f.data[3], 0);  // bytes past dlc are not on the wire
    EXPECT_EQ(t, 5000);
  }
  protocol::CanFrame f;
  EXPECT_EQ(a.receive(&f, nullptr, 0), CanStatus::kTimeout);  // not its own frame
}

TEST_F(HalLoopbackCanBus, ReceiveOwnFramesWhenAsked) {
  LoopbackCanBus a(network_, /*receive_own_frames=*/true);
  ASSERT_EQ(a.send(make_frame(0x10, 1, 7), 0), CanStatus::kOk);
  protocol::CanFrame f;
  ASSERT_EQ(a.receive(&f, nullptr, 0), CanStatus::kOk);
  EXPECT_EQ(f.id, 0x10u);
}

TEST_F(HalLoopbackCanBus, FramesKeepTheirOrderAndSendTimes) {
  LoopbackCanBus a(network_), b(network_);
  for (uint8_t i = 0; i < 5; ++i) {
    ASSERT_EQ(a.send(make_frame(0x100 + i, 1, i), 0), CanStatus::kOk);
    clock_.advance_ns(1000);
  }
  for (uint8_t i = 0; i < 5; ++i) {
    protocol::CanFrame f;
    int64_t t = 0;
    ASSERT_EQ(b.receive(&f, &t, 0), CanStatus::kOk);
    EXPECT_EQ(f.id, 0x100u + i);
    EXPECT_EQ(t, 5000 + 1000 * i);
  }
}

TEST_F(HalLoopbackCanBus, FiltersSelectFramesAndEmptyFilterListReceivesNothing) {
  LoopbackCanBus a(network_), b(network_);
  const CanFilter filters[] = {{0x060, 0x7E0}, {0x200, 0x7FF}};  // node 3 (id >> 5 == 3), and exactly 0x200
  ASSERT_EQ(b.set_filters(filters, 2), CanStatus::kOk);
  for (uint32_t id : {0x05Fu, 0x060u, 0x07Fu, 0x080u, 0x200u, 0x201u}) ASSERT_EQ(a.send(make_frame(id, 0, 0), 0), CanStatus::kOk);
  protocol::CanFrame f;
  uint32_t got[3] = {};
  for (uint32_t& id : got) {
    ASSERT_EQ(b.receive(&f, nullptr, 0), CanStatus::kOk);
    id = f.id;
  }
  EXPECT_EQ(got[0], 0x060u);
  EXPECT_EQ(got[1], 0x07Fu);
  EXPECT_EQ(got[2], 0x200u);
  EXPECT_EQ(b.receive(&f, nullptr, 0), CanStatus::kTimeout);

  ASSERT_EQ(b.set_filters(nullptr, 0), CanStatus::kOk);
  ASSERT_EQ(a.send(make_frame(0x060, 0, 0), 0), CanStatus::kOk);
  EXPECT_EQ(b.receive(&f, nullptr, 0), CanStatus::kTimeout);
}

TEST_F(HalLoopbackCanBus, BadInputGetsAStatus) {
  LoopbackCanBus a(network_);
  EXPECT_EQ(a.send(make_frame(0x800, 1, 0), 0), CanStatus::kInvalidArgument);
  EXPECT_EQ(a.send(make_frame(0x100, 9, 0), 0), CanStatus::kInvalidArgument);
  EXPECT_EQ(a.receive(nullptr, nullptr, 0), CanStatus::kInvalidArgument);
  const CanFilter bad_id{0x800, 0x7FF};
  const CanFilter bad_mask{0x100, 0xFFF};
  EXPECT_EQ(a.set_filters(&bad_id, 1), CanStatus::kInvalidArgument);
  EXPECT_EQ(a.set_filters(&bad_mask, 1), CanStatus::kInvalidArgument);
  EXPECT_EQ(a.set_filters(nullptr, 1), CanStatus::kInvalidArgument);
  CanFilter many[kMaxCanFilters + 1] = {};
  EXPECT_EQ(a.set_filters(many, kMaxCanFilters + 1), CanStatus::kInvalidArgument);
  EXPECT_EQ(a.set_filters(many, kMaxCanFilters), CanStatus::kOk);
}

TEST_F(HalLoopbackCanBus, FullQueueDropsNewFramesAndCountsThem) {
  LoopbackCanBus a(network_), b(network_);
  for (size_t i = 0; i < LoopbackCanBus::kQueueCapacity + 3; ++i) {
    ASSERT_EQ(a.send(make_frame(static_cast<uint32_t>(i), 0, 0), 0), CanStatus::kOk);
  }
  EXPECT_EQ(b.error_counters().rx_overflows, 3u);
  protocol::CanFrame f;
  for (size_t i = 0; i < LoopbackCanBus::kQueueCapacity; ++i) {
    ASSERT_EQ(b.receive(&f, nullptr, 0), CanStatus::kOk);
    EXPECT_EQ(f.id, i);  // the oldest frames were kept
  }
  EXPECT_EQ(b.receive(&f, nullptr, 0), CanStatus::kTimeout);
}

TEST_F(HalLoopbackCanBus, BusOffNodeNeitherSendsNorReceivesUntilRecovered) {
  LoopbackCanBus a(network_), b(network_);
  a.inject_error_state(CanBusState::kErrorPassive, 140, 3);
  EXPECT_EQ(a.state(), CanBusState::kErrorPassive);
  EXPECT_EQ(a.error_counters().tx_error_count, 140);
  EXPECT_EQ(a.error_counters().rx_error_count, 3);
  EXPECT_EQ(a.send(make_frame(0x1, 0, 0), 0), CanStatus::kOk);  // passive nodes still transmit

  a.inject_error_state(CanBusState::kBusOff, 255, 3);
  a.inject_error_state(CanBusState::kBusOff, 255, 3);
  EXPECT_EQ(a.state(), CanBusState::kBusOff);
  EXPECT_EQ(a.error_counters().bus_off_events, 1u);
  EXPECT_EQ(a.send(make_frame(0x2, 0, 0), 0), CanStatus::kBusOff);
  ASSERT_EQ(b.send(make_frame(0x3, 0, 0), 0), CanStatus::kOk);
  protocol::CanFrame f;
  EXPECT_EQ(a.receive(&f, nullptr, 0), CanStatus::kTimeout);

  a.inject_error_state(CanBusState::kErrorActive, 0, 0);
  EXPECT_EQ(a.send(make_frame(0x4, 0, 0), 0), CanStatus::kOk);
  ASSERT_EQ(b.receive(&f, nullptr, 0), CanStatus::kOk);
  EXPECT_EQ(f.id, 0x1u);
  ASSERT_EQ(b.receive(&f, nullptr, 0), CanStatus::kOk);
  EXPECT_EQ(f.id, 0x4u);  // 0x2 was never sent
}

TEST_F(HalLoopbackCanBus, WaitingReceiverWakesWhenAnotherThreadSends) {
  LoopbackCanBus a(network_), b(network_);
  protocol::CanFrame got;
  CanStatus status = CanStatus::kIoError;
  std::thread receiver([&] { status = b.receive(&got, nullptr, kCanWaitForever_ns); });
  ASSERT_EQ(a.send(make_frame(0x321, 2, 9), 0), CanStatus::kOk);
  receiver.join();
  EXPECT_EQ(status, CanStatus::kOk);
  EXPECT_EQ(got.id, 0x321u);
}

TEST_F(HalLoopbackCanBus, TimedReceiveOnAQuietBusTimesOut) {
  LoopbackCanBus a(network_);
  protocol::CanFrame f;
  EXPECT_EQ(a.receive(&f, nullptr, 1000000), CanStatus::kTimeout);
}

TEST_F(HalLoopbackCanBus, NodesBeyondCapacityStayDetachedAndDetachOnDestruction) {
  std::unique_ptr<LoopbackCanBus> nodes[LoopbackCanNetwork::kMaxNodes];
  for (auto& n : nodes) n = std::make_unique<LoopbackCanBus>(network_);
  LoopbackCanBus extra(network_);
  EXPECT_FALSE(extra.is_attached());
  EXPECT_EQ(extra.send(make_frame(0x1, 0, 0), 0), CanStatus::kNotOpen);
  protocol::CanFrame f;
  EXPECT_EQ(extra.receive(&f, nullptr, 0), CanStatus::kNotOpen);
  EXPECT_EQ(extra.set_filters(nullptr, 0), CanStatus::kNotOpen);
  nodes[0].reset();
  EXPECT_EQ(network_.node_count(), LoopbackCanNetwork::kMaxNodes - 1);
  ASSERT_EQ(nodes[1]->send(make_frame(0x5, 0, 0), 0), CanStatus::kOk);  // no dangling node gets it
  ASSERT_EQ(nodes[2]->receive(&f, nullptr, 0), CanStatus::kOk);
}

}  // namespace
}  // namespace softjoint::hal
