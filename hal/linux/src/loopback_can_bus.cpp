#include "softjoint/hal/linux/loopback_can_bus.hpp"

#include <chrono>

namespace softjoint::hal {

size_t LoopbackCanNetwork::node_count() const {
  std::lock_guard<std::mutex> lock(mutex_);
  size_t n = 0;
  for (const LoopbackCanBus* node : nodes_) n += node != nullptr ? 1 : 0;
  return n;
}

LoopbackCanBus::LoopbackCanBus(LoopbackCanNetwork& network, bool receive_own_frames)
    : network_(network), receive_own_frames_(receive_own_frames) {
  std::lock_guard<std::mutex> lock(network_.mutex_);
  for (LoopbackCanBus*& slot : network_.nodes_) {
    if (slot == nullptr) {
      slot = this;
      attached_ = true;
      break;
    }
  }
}

LoopbackCanBus::~LoopbackCanBus() {
  std::lock_guard<std::mutex> lock(network_.mutex_);
  for (LoopbackCanBus*& slot : network_.nodes_) {
    if (slot == this) slot = nullptr;
  }
}

bool LoopbackCanBus::accepts(uint32_t id) const {
  for (size_t i = 0; i < filter_count_; ++i) {
    if (can_filter_accepts(filters_[i], id)) return true;
  }
  return false;
}

void LoopbackCanBus::enqueue(const Entry& entry) {
  if (state_ == CanBusState::kBusOff || !accepts(entry.frame.id)) return;
  if (size_ == kQueueCapacity) {
    ++counters_.rx_overflows;  // like a full socket queue: the new frame is the one lost
    return;
  }
  queue_[(head_ + size_) % kQueueCapacity] = entry;
  ++size_;
}

CanStatus LoopbackCanBus::send(const protocol::CanFrame& frame, int64_t /*timeout_ns*/) {
  if (!attached_) return CanStatus::kNotOpen;
  if (validate_can_frame(frame) != CanStatus::kOk) return CanStatus::kInvalidArgument;
  std::lock_guard<std::mutex> lock(network_.mutex_);
  if (state_ == CanBusState::kBusOff) return CanStatus::kBusOff;
  Entry entry{frame, network_.clock_.now_ns()};
  // Bytes past dlc are not on the wire; receivers see zeros there, as from SocketCanBus.
  for (int i = frame.dlc; i < protocol::kMaxClassicCanPayload; ++i) entry.frame.data[i] = 0;
  for (LoopbackCanBus* node : network_.nodes_) {
    if (node != nullptr && (node != this || receive_own_frames_)) node->enqueue(entry);
  }
  network_.delivered_.notify_all();
  return CanStatus::kOk;
}

CanStatus LoopbackCanBus::receive(protocol::CanFrame* frame, int64_t* timestamp_ns, int64_t timeout_ns) {
  if (!attached_) return CanStatus::kNotOpen;
  if (frame == nullptr) return CanStatus::kInvalidArgument;
  std::unique_lock<std::mutex> lock(network_.mutex_);
  const auto have_frame = [this] { return size_ > 0; };
  if (timeout_ns < 0) {
    network_.delivered_.wait(lock, have_frame);
  } else if (timeout_ns > 0) {
    network_.delivered_.wait_for(lock, std::chrono::nanoseconds(timeout_ns), have_frame);
  }
  if (size_ == 0) return CanStatus::kTimeout;
  const Entry& entry = queue_[head_];
  *frame = entry.frame;
  if (timestamp_ns != nullptr) *timestamp_ns = entry.timestamp_ns;
  head_ = (head_ + 1) % kQueueCapacity;
  --size_;
  return CanStatus::kOk;
}

CanStatus LoopbackCanBus::set_filters(const CanFilter* filters, size_t count) {
  if (!attached_) return CanStatus::kNotOpen;
  if (count > kMaxCanFilters || (count > 0 && filters == nullptr)) return CanStatus::kInvalidArgument;
  for (size_t i = 0; i < count; ++i) {
    if (filters[i].id > kMaxStandardCanId || filters[i].mask > kMaxStandardCanId) return CanStatus::kInvalidArgument;
  }
  std::lock_guard<std::mutex> lock(network_.mutex_);
  for (size_t i = 0; i < count; ++i) filters_[i] = filters[i];
  filter_count_ = count;
  return CanStatus::kOk;
}

CanBusState LoopbackCanBus::state() const {
  std::lock_guard<std::mutex> lock(network_.mutex_);
  return state_;
}

CanErrorCounters LoopbackCanBus::error_counters() const {
  std::lock_guard<std::mutex> lock(network_.mutex_);
  return counters_;
}

void LoopbackCanBus::inject_error_state(CanBusState state, uint8_t tx_error_count, uint8_t rx_error_count) {
  std::lock_guard<std::mutex> lock(network_.mutex_);
  if (state == CanBusState::kBusOff && state_ != CanBusState::kBusOff) ++counters_.bus_off_events;
  ++counters_.error_frames;
  state_ = state;
  counters_.tx_error_count = tx_error_count;
  counters_.rx_error_count = rx_error_count;
}

}  // namespace softjoint::hal
