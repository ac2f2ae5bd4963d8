#pragma once
// The CAN bus as the code above it sees one: send and receive classic frames with timeouts, acceptance filters,
// and the controller's error state. Implemented by hal/linux's SocketCanBus (raw SocketCAN) and LoopbackCanBus
// (in memory, for unit tests), and by a board's CAN driver. No platform header, no heap, no exceptions: every
// failure is a CanStatus, so the firmware can include this too.

#include <cstddef>
#include <cstdint>

#include "softjoint/protocol/can_frame.hpp"

namespace softjoint::hal {

enum class CanStatus : uint8_t {
  kOk = 0,
  kTimeout,          // nothing received / the frame could not be queued before the timeout
  kInvalidArgument,  // null pointer, id > 0x7FF, dlc > 8, too many filters, bad interface name
  kNotOpen,          // the bus was never opened (or was closed)
  kNoDevice,         // no such interface, or it went away
  kNetworkDown,      // the interface is down (also what a SocketCAN controller in bus-off without restart says)
  kBusOff,           // the controller is bus-off: nothing is sent until it recovers
  kNoBuffer,         // the transmit queue stayed full until the timeout
  kPermissionDenied, // the OS refused (sockets, interface access)
  kUnsupported,      // the OS has no CAN support (no AF_CAN / CAN_RAW in this kernel)
  kIoError,          // anything else the OS reported
};

// A short human-readable name for logs; never null (unknown values give "unknown").
constexpr const char* to_string(CanStatus status) {
  switch (status) {
    case CanStatus::kOk: return "ok";
    case CanStatus::kTimeout: return "timeout";
    case CanStatus::kInvalidArgument: return "invalid argument";
    case CanStatus::kNotOpen: return "not open";
    case CanStatus::kNoDevice: return "no such device";
    case CanStatus::kNetworkDown: return "network down";
    case CanStatus::kBusOff: return "bus-off";
    case CanStatus::kNoBuffer: return "transmit queue full";
    case CanStatus::kPermissionDenied: return "permission denied";
    case CanStatus::kUnsupported: return "CAN not supported by the OS";
    case CanStatus::kIoError: return "I/O error";
  }
  return "unknown";
}

// ISO 11898-1 fault confinement, as the controller reports it (warning = a counter reached 96).
enum class CanBusState : uint8_t { kErrorActive = 0, kErrorWarning, kErrorPassive, kBusOff };

constexpr const char* to_string(CanBusState state) {
  switch (state) {
    case CanBusState::kErrorActive: return "error-active";
    case CanBusState::kErrorWarning: return "error-warning";
    case CanBusState::kErrorPassive: return "error-passive";
    case CanBusState::kBusOff: return "bus-off";
  }
  return "unknown";
}

struct CanErrorCounters {
  uint8_t tx_error_count = 0;    // TEC, last value the controller reported (0 if it never did)
  uint8_t rx_error_count = 0;    // REC, same
  uint32_t error_frames = 0;     // error frames / error reports received from the controller
  uint32_t bus_off_events = 0;   // transitions into bus-off
  uint32_t rx_overflows = 0;     // frames lost because a receive queue was full
  uint32_t tx_timeouts = 0;      // send() calls that gave up (kTimeout / kNoBuffer)
};

// Accept a frame when (frame.id & mask) == (id & mask); both 11-bit. mask 0 accepts everything.
struct CanFilter {
  uint32_t id = 0;
  uint32_t mask = 0;
};

inline constexpr size_t kMaxCanFilters = 16;
inline constexpr uint32_t kMaxStandardCanId = 0x7FF;

// Timeouts are in nanoseconds: 0 = do not wait, negative = wait forever.
inline constexpr int64_t kCanWaitForever_ns = -1;

class CanBus {
 public:
  virtual ~CanBus() = default;

  // Queue one data frame for transmission. Returns kOk once the controller / OS accepted it.
  virtual CanStatus send(const protocol::CanFrame& frame, int64_t timeout_ns) = 0;

  // Wait up to timeout_ns for the next data frame that passes the filters. *timestamp_ns (may be null) gets the
  // receive time on the bus's timestamp clock (SocketCanBus: the kernel's CLOCK_REALTIME, as candump prints it;
  // LoopbackCanBus: its Clock). Error reports are consumed on the way and update state() and error_counters();
  // they are never returned as frames.
  virtual CanStatus receive(protocol::CanFrame* frame, int64_t* timestamp_ns, int64_t timeout_ns) = 0;

  // Replace the acceptance filters: a frame is received when any filter accepts it. count 0 receives no data
  // frames (error tracking goes on). A new bus accepts everything. At most kMaxCanFilters.
  virtual CanStatus set_filters(const CanFilter* filters, size_t count) = 0;

  virtual CanBusState state() const = 0;
  virtual CanErrorCounters error_counters() const = 0;
};

// True when the filter accepts id (both compared on 11 bits).
constexpr bool can_filter_accepts(const CanFilter& filter, uint32_t id) {
  return ((id ^ filter.id) & filter.mask & kMaxStandardCanId) == 0;
}

// kOk when frame can go on a classic CAN bus: id <= 0x7FF, dlc <= 8.
constexpr CanStatus validate_can_frame(const protocol::CanFrame& frame) {
  return (frame.id <= kMaxStandardCanId && frame.dlc <= protocol::kMaxClassicCanPayload)
             ? CanStatus::kOk
             : CanStatus::kInvalidArgument;
}

}  // namespace softjoint::hal
