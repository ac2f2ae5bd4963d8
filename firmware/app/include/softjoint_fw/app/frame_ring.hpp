#pragma once
// A fixed-capacity single-producer single-consumer queue of CAN frames between two execution contexts (a
// receive interrupt or the main loop on one side, the inner tick on the other). Each index is written by one
// side only and published with release ordering after the slot, so the other side never sees a half-written
// frame. Full: push() refuses and counts the drop. Capacity must be a power of two.

#include <atomic>
#include <cstddef>
#include <cstdint>

#include "softjoint/protocol/can_frame.hpp"

namespace softjoint::fw::app {

template <std::size_t Capacity>
class FrameRing {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0, "capacity must be a power of two");

 public:
  // Producer side.
  bool push(const protocol::CanFrame& frame) {
    const uint32_t head = head_.load(std::memory_order_relaxed);
    const uint32_t tail = tail_.load(std::memory_order_acquire);
    if (head - tail >= Capacity) {
      dropped_.store(dropped_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
      return false;
    }
    slots_[head & (Capacity - 1)] = frame;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  // Consumer side.
  bool pop(protocol::CanFrame* frame) {
    const uint32_t tail = tail_.load(std::memory_order_relaxed);
    const uint32_t head = head_.load(std::memory_order_acquire);
    if (head == tail) return false;
    *frame = slots_[tail & (Capacity - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  std::size_t size() const {
    return static_cast<std::size_t>(head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire));
  }
  uint32_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  protocol::CanFrame slots_[Capacity];
  std::atomic<uint32_t> head_{0};  // next slot to write (producer)
  std::atomic<uint32_t> tail_{0};  // next slot to read (consumer)
  std::atomic<uint32_t> dropped_{0};
};

}  // namespace softjoint::fw::app
