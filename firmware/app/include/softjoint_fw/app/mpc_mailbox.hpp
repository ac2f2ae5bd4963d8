#pragma once
// The hand-off of one MPC step between the inner tick (high priority) and the MPC context (lower priority).
//
// One request and one result slot and a state word: idle -> requested (inner tick posted a request) -> solving
// (the MPC context took it) -> done (the result is written) -> idle (the inner tick took the result). Each side
// writes a slot only in the states that belong to it, and the state is stored with release and loaded with
// acquire ordering after/before the slot is touched, so neither side can read a half-written request or result.
// On a single-core Cortex-M the inner tick can preempt the MPC context but not the reverse; the same protocol
// also holds for two host threads (the unit test uses one).

#include <atomic>
#include <cstdint>

#include "softjoint/joint/joint_controller.hpp"

namespace softjoint::fw::app {

class MpcMailbox {
 public:
  enum class State : uint32_t { kIdle = 0, kRequested, kSolving, kDone };

  // Inner tick: posts a request. False (nothing changed) while the previous one is not yet taken back: an MPC
  // overrun.
  bool post(const joint::MpcRequest& request) {
    joint::MpcRequest* slot = idle_slot();
    if (slot == nullptr) return false;
    *slot = request;
    publish();
    return true;
  }
  // Inner tick, the same in place: the request slot while the mailbox is idle (nullptr otherwise), to be filled
  // and then handed over by publish(). The MPC context reads the slot only after publish().
  joint::MpcRequest* idle_slot() {
    return state_.load(std::memory_order_acquire) == static_cast<uint32_t>(State::kIdle) ? &request_ : nullptr;
  }
  void publish() { state_.store(static_cast<uint32_t>(State::kRequested), std::memory_order_release); }
  // Inner tick: takes a finished result (and the work it cost). False when none is done.
  bool take(joint::MpcResult* result, uint32_t* work) {
    if (state_.load(std::memory_order_acquire) != static_cast<uint32_t>(State::kDone)) return false;
    *result = result_;
    *work = work_;
    state_.store(static_cast<uint32_t>(State::kIdle), std::memory_order_release);
    return true;
  }

  // MPC context: the posted request, if there is one; the state becomes kSolving.
  bool begin(joint::MpcRequest* request) {
    if (state_.load(std::memory_order_acquire) != static_cast<uint32_t>(State::kRequested)) return false;
    *request = request_;
    state_.store(static_cast<uint32_t>(State::kSolving), std::memory_order_release);
    return true;
  }
  // MPC context: publishes the result of the request taken by begin().
  void finish(const joint::MpcResult& result, uint32_t work) {
    result_ = result;
    work_ = work;
    state_.store(static_cast<uint32_t>(State::kDone), std::memory_order_release);
  }

  State state() const { return static_cast<State>(state_.load(std::memory_order_acquire)); }
  bool busy() const { return state() != State::kIdle; }

 private:
  std::atomic<uint32_t> state_{static_cast<uint32_t>(State::kIdle)};
  joint::MpcRequest request_;
  joint::MpcResult result_;
  uint32_t work_ = 0;
};

}  // namespace softjoint::fw::app
