#pragma once
// hal::CanBus on a Linux SocketCAN interface (can0, vcan0, ...) through a raw CAN socket: classic 11-bit data
// frames, kernel-side acceptance filters, error frames decoded into bus state and counters, and the kernel's
// receive timestamps. The socket is non-blocking; waits are poll() with the caller's timeout.

#include <cstddef>
#include <cstdint>

#include "softjoint/hal/can_bus.hpp"

namespace softjoint::hal {

struct SocketCanOptions {
  // CAN_RAW_LOOPBACK: other sockets on this machine see the frames this one sends (the kernel's default; the
  // controller and plant processes on one vcan rely on it).
  bool local_loopback = true;
  // CAN_RAW_RECV_OWN_MSGS: this socket also receives what it sent.
  bool receive_own_frames = false;
  // CAN_RAW_ERR_FILTER: subscribe to the controller's error frames (bus-off, passive, counters, ...).
  bool error_reports = true;
};

class SocketCanBus final : public CanBus {
 public:
  SocketCanBus() = default;
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;
  SocketCanBus(SocketCanBus&& other) noexcept;
  SocketCanBus& operator=(SocketCanBus&& other) noexcept;

  // Opens and binds a raw socket on interface_name. kInvalidArgument for a null, empty or too long name,
  // kNoDevice when there is no such interface, kUnsupported when the kernel has no CAN (EAFNOSUPPORT).
  // Re-opening closes the previous socket first.
  CanStatus open(const char* interface_name, const SocketCanOptions& options = {});
  void close();
  bool is_open() const { return fd_ >= 0; }
  // The socket, for a poll() that waits on several things; -1 when closed. Do not read from it directly.
  int native_handle() const { return fd_; }

  CanStatus send(const protocol::CanFrame& frame, int64_t timeout_ns) override;
  CanStatus receive(protocol::CanFrame* frame, int64_t* timestamp_ns, int64_t timeout_ns) override;
  CanStatus set_filters(const CanFilter* filters, size_t count) override;
  CanBusState state() const override { return state_; }
  // rx_overflows includes the frames the kernel dropped because this socket's queue was full (SO_RXQ_OVFL); the
  // kernel reports that count with the next frame that does get through, so it lags until one arrives.
  CanErrorCounters error_counters() const override;

 private:
  int fd_ = -1;
  CanBusState state_ = CanBusState::kErrorActive;
  CanErrorCounters counters_{};
  uint32_t socket_drops_ = 0;  // SO_RXQ_OVFL: frames the kernel dropped because this socket's queue was full
};

}  // namespace softjoint::hal
