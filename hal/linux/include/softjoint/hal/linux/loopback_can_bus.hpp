#pragma once
// An in-memory CAN network for unit tests of code above the bus (codecs, node logic, supervisors): every
// LoopbackCanBus attached to a LoopbackCanNetwork receives what the others send, through the same filters and
// error-state rules as a real bus. Thread-safe, so two nodes may run in two threads. It is NOT a stand-in for
// SocketCAN in integration tests (those run on vcan through ./softjoint vcan).

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>

#include "softjoint/hal/can_bus.hpp"
#include "softjoint/hal/clock.hpp"

namespace softjoint::hal {

class LoopbackCanBus;

class LoopbackCanNetwork {
 public:
  static constexpr size_t kMaxNodes = 8;
  // clock stamps each frame when it is sent (must outlive the network).
  explicit LoopbackCanNetwork(const Clock& clock) : clock_(clock) {}
  LoopbackCanNetwork(const LoopbackCanNetwork&) = delete;
  LoopbackCanNetwork& operator=(const LoopbackCanNetwork&) = delete;
  size_t node_count() const;

 private:
  friend class LoopbackCanBus;
  const Clock& clock_;
  mutable std::mutex mutex_;
  std::condition_variable delivered_;
  LoopbackCanBus* nodes_[kMaxNodes] = {};
};

class LoopbackCanBus final : public CanBus {
 public:
  static constexpr size_t kQueueCapacity = 64;  // frames; more are dropped and counted as rx_overflows

  // Attaches to network (which must outlive the bus). When the network already has kMaxNodes nodes the bus
  // stays detached and every call returns kNotOpen.
  explicit LoopbackCanBus(LoopbackCanNetwork& network, bool receive_own_frames = false);
  ~LoopbackCanBus() override;
  LoopbackCanBus(const LoopbackCanBus&) = delete;
  LoopbackCanBus& operator=(const LoopbackCanBus&) = delete;

  bool is_attached() const { return attached_; }

  // Never waits: the wire is infinitely fast. A bus-off node cannot send (kBusOff).
  CanStatus send(const protocol::CanFrame& frame, int64_t timeout_ns) override;
  // Waits in real time (std::condition_variable) for a frame; *timestamp_ns is the network clock at send time.
  CanStatus receive(protocol::CanFrame* frame, int64_t* timestamp_ns, int64_t timeout_ns) override;
  CanStatus set_filters(const CanFilter* filters, size_t count) override;
  CanBusState state() const override;
  CanErrorCounters error_counters() const override;

  // Fault injection, as a controller would report it: sets the state and the TEC/REC values. Entering bus-off
  // counts a bus-off event; a bus-off node neither sends nor receives until set back.
  void inject_error_state(CanBusState state, uint8_t tx_error_count, uint8_t rx_error_count);

 private:
  struct Entry {
    protocol::CanFrame frame;
    int64_t timestamp_ns;
  };
  bool accepts(uint32_t id) const;   // filters; caller holds the network mutex
  void enqueue(const Entry& entry);  // caller holds the network mutex

  LoopbackCanNetwork& network_;
  bool attached_ = false;
  bool receive_own_frames_;
  CanFilter filters_[kMaxCanFilters] = {};
  size_t filter_count_ = 1;  // one filter with mask 0: accept everything
  Entry queue_[kQueueCapacity] = {};
  size_t head_ = 0;
  size_t size_ = 0;
  CanBusState state_ = CanBusState::kErrorActive;
  CanErrorCounters counters_{};
};

}  // namespace softjoint::hal
