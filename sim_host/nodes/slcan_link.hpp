#pragma once
// The plant node's SLCAN stream transport: the two buses of the simulated board (system and plant I/O) over one
// SLCAN byte stream, here a TCP connection to QEMU's `-serial tcp:...,server=on` (the mps2_an386 board's UART0).
// SlcanLink owns the connection and splits the received frames by bus (protocol/slcan_routing.hpp); its two
// SlcanCanBus views are hal::CanBus objects, so BusControllerEndpoint runs over them unchanged.
//
// The system view can receive its own frames (as SocketCAN's CAN_RAW_RECV_OWN_MSGS does): BusControllerEndpoint
// uses them as its ordering proof on SocketCAN; on one stream the order is given anyway, and the echo is queued
// only after the frame was written. Lines that are not frames (the board's CR / BEL replies) are counted and
// dropped. Host only (POSIX sockets, std::deque).

#include <cstdint>
#include <deque>
#include <string>

#include "softjoint/hal/can_bus.hpp"
#include "softjoint/protocol/slcan.hpp"

namespace softjoint::nodes {

struct SlcanLinkStats {
  uint64_t frames_sent = 0;
  uint64_t frames_received = 0;
  uint64_t replies = 0;       // CR lines (OK replies)
  uint64_t error_replies = 0; // BEL
  uint64_t bad_lines = 0;     // lines that are neither a frame nor a reply
};

class SlcanLink;

class SlcanCanBus final : public hal::CanBus {
 public:
  SlcanCanBus(SlcanLink* link, bool plant_io, bool receive_own_frames)
      : link_(link), plant_io_(plant_io), own_(receive_own_frames) {}
  hal::CanStatus send(const protocol::CanFrame& frame, int64_t timeout_ns) override;
  hal::CanStatus receive(protocol::CanFrame* frame, int64_t* timestamp_ns, int64_t timeout_ns) override;
  hal::CanStatus set_filters(const hal::CanFilter* filters, size_t count) override;
  hal::CanBusState state() const override { return hal::CanBusState::kErrorActive; }
  hal::CanErrorCounters error_counters() const override { return counters_; }

 private:
  friend class SlcanLink;
  bool accepts(uint32_t id) const;

  SlcanLink* link_;
  bool plant_io_;
  bool own_;
  std::deque<protocol::CanFrame> rx_;
  hal::CanFilter filters_[hal::kMaxCanFilters];
  size_t filter_count_ = 0;
  bool filtered_ = false;  // false: accept everything (a new bus)
  hal::CanErrorCounters counters_;
};

class SlcanLink {
 public:
  SlcanLink() : system_(this, false, true), plant_(this, true, false) {}
  ~SlcanLink();
  SlcanLink(const SlcanLink&) = delete;
  SlcanLink& operator=(const SlcanLink&) = delete;

  // endpoint "tcp:HOST:PORT": connects (retrying until timeout_s, the emulator may still be starting) and opens
  // the channel ("O"). False with a reason.
  bool connect(const std::string& endpoint, double timeout_s, std::string* error);
  // Closes the channel ("C": the board prints its statistics) and the connection. Idempotent.
  void close();

  hal::CanBus* system_bus() { return &system_; }
  hal::CanBus* plant_bus() { return &plant_; }
  const SlcanLinkStats& stats() const { return stats_; }
  bool connected() const { return fd_ >= 0; }

  // Writes one frame line (waiting up to timeout_ns for room; negative = forever).
  hal::CanStatus write_frame(const protocol::CanFrame& frame, int64_t timeout_ns);
  // Reads what has arrived, waiting up to timeout_ns for the first byte (0 = only what is there), and routes
  // complete frame lines to the two views. kOk if the stream is alive, kNoDevice once the peer closed it.
  hal::CanStatus pump(int64_t timeout_ns);

 private:
  hal::CanStatus write_all(const char* data, size_t length, int64_t timeout_ns);
  void on_line();

  int fd_ = -1;
  protocol::slcan::LineAssembler assembler_;
  SlcanCanBus system_;
  SlcanCanBus plant_;
  SlcanLinkStats stats_;
};

}  // namespace softjoint::nodes
