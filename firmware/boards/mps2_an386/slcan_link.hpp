#pragma once
// The mps2_an386 board's CAN: one SLCAN (Lawicel ASCII) link on UART0 carrying both of the simulated board's
// buses -- the system bus and the plant I/O bus -- in the order the plant node sends them (one stream, so an
// operator frame sent before a lockstep_tick is always seen before it). Frames are routed by command: the plant
// I/O messages (valve command, pressure sample, IMU accel and gyro, lockstep tick) to the plant queue, the rest
// to the system queue. The same codec (core protocol/slcan.hpp) runs on the host end (sim_host/nodes/slcan_*).
//
// Runs in the main loop (poll()), below both interrupts. Lawicel commands answered: O/C (open/close the channel;
// frames are accepted either way, a close is reported to the application), S0-S8 (bit rate, accepted and
// ignored), V (version "V1013"), N (serial "NSJ01"), F (status flags "F00"), Z (time stamps: only Z0). Anything
// else, and any malformed frame line, is answered with BEL and counted. Received frames are not acknowledged
// with 'z' (python-can and the plant node do not need it, and it would double the traffic of a lockstep tick).

#include <cstddef>
#include <cstdint>

#include "cmsdk_uart.hpp"
#include "softjoint/protocol/slcan.hpp"
#include "softjoint_fw/app/frame_ring.hpp"

namespace softjoint::board {

struct SlcanLinkCounters {
  uint32_t lines = 0;
  uint32_t frames_in = 0;
  uint32_t frames_out = 0;
  uint32_t bad_lines = 0;       // malformed frames, unknown commands, overlong lines
  uint32_t rx_dropped = 0;      // frames lost because a receive queue was full
  uint32_t lockstep_ticks = 0;
  uint32_t closes = 0;
};

class SlcanLink {
 public:
  using Ring = fw::app::FrameRing<64>;
  using TickHook = void (*)();

  explicit SlcanLink(CmsdkUart& uart) : uart_(uart) {}
  void init(std::uint32_t baud) { uart_.init(baud); }
  // Called (from poll) after a lockstep_tick frame was queued: the board pends its inner tick.
  void set_lockstep_hook(TickHook hook) { on_lockstep_ = hook; }

  // Moves bytes: received lines into the queues (at most max_bytes per call), queued frames out.
  void poll(std::size_t max_bytes);

  Ring& system_rx() { return system_rx_; }
  Ring& plant_rx() { return plant_rx_; }
  Ring& tx() { return tx_; }
  const SlcanLinkCounters& counters() const { return counters_; }
  bool take_close() {
    const bool c = close_pending_;
    close_pending_ = false;
    return c;
  }
  bool is_open() const { return open_; }

 private:
  void handle_line();
  void reply(const char* text);
  void pump_tx();

  UartDriver uart_;
  protocol::slcan::LineAssembler assembler_;
  Ring system_rx_;
  Ring plant_rx_;
  Ring tx_;  // filled by the inner tick, drained here
  TickHook on_lockstep_ = nullptr;
  // The line being written: a reply or an encoded frame, sent a byte at a time as the UART takes them.
  char out_[protocol::slcan::kMaxFrameChars] = {};
  std::size_t out_length_ = 0;
  std::size_t out_sent_ = 0;
  char reply_[8] = {};
  std::size_t reply_length_ = 0;  // a reply waiting for out_ to be free
  bool open_ = false;
  bool close_pending_ = false;
  SlcanLinkCounters counters_;
};

}  // namespace softjoint::board
