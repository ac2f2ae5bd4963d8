#pragma once
// The firmware application's BoardPort on Linux: what softjoint_controller_node runs JointApp on (the same
// JointApp the boards run, firmware/app), so host-in-the-loop exercises the board's drain / tick / send, its
// parameter storage, the held-back parameter frames and the overrun accounting.
//
//   - system bus and plant I/O bus: two hal::CanBus (SocketCAN vcan0 / vcan1 in the node, loopback in tests).
//     pump() reads whatever the sockets hold into two rings (frame_ring.hpp), so a socket does not overflow
//     while the loop waits; a ring that is full leaves the rest in the socket (its drops are the socket's count).
//     The inner tick then drains the rings, then the sockets.
//   - now_us(): a hal::Clock (CLOCK_MONOTONIC in the node), in microseconds from the time set by start_clock_at().
//     Should the clock read earlier than before (a step back), time holds at the last value and the step is
//     counted: the controller's time never goes back.
//   - sensors and valves: none; the simulated board's sensors and valves are plant I/O frames.
//   - the MPC context: request_mpc() only notes the request; the node's loop runs JointApp::mpc_work() after the
//     inner tick (synchronously: the next tick takes the result, as on a board whose solve fits in a period).
//   - parameter storage: a file holding the flash sector's record (param_record.hpp: magic, schema version
//     protocol::kParamSchemaVersion, entries, CRC-32). Written to FILE.tmp, fsync'ed and renamed over FILE, so a
//     crash leaves the old record or the new one. A record that fails its CRC or carries another schema version is
//     refused with a message on stderr; JointApp then runs the defaults and the heartbeat says stored_params
//     refused. No file configured: nothing is stored (a store fails, counted by JointApp).
//   - work counter: nanoseconds of the clock (instructions cannot be counted on Linux), so AppStats' work figures
//     and telemetry's solve time are in ns here; the instruction budgets (mpc_over_budget, mpc_overruns_target)
//     compare ns with instructions and mean nothing on this board.
//   - watchdog: none (kick_watchdog counts); the node's --tick-timeout stands in for it in lockstep.

#include <cstdint>
#include <functional>
#include <limits>
#include <string>

#include "softjoint/hal/can_bus.hpp"
#include "softjoint/hal/clock.hpp"
#include "softjoint_fw/app/board_port.hpp"
#include "softjoint_fw/app/frame_ring.hpp"

namespace softjoint::nodes {

struct LinuxPortSettings {
  std::string param_file;                  // empty: no parameter storage
  uint8_t plant_node = 1;                  // the lockstep_tick frames of this node are counted by pump()
  int64_t plant_send_timeout_ns = 0;       // lockstep waits for room (the plant waits for the valve command)
};

struct LinuxPortCounters {
  uint64_t system_received = 0;  // frames read from the system bus
  uint64_t plant_received = 0;
  uint64_t system_sent = 0;
  uint64_t heartbeats_sent = 0;
  uint64_t telemetry_sent = 0;
  uint64_t send_failures = 0;    // both buses
  uint64_t clock_steps_back = 0;
  uint64_t watchdog_kicks = 0;
};

// Reads and writes a parameter file (the record of param_record.hpp). load: kNone when the file does not exist;
// kRefused, with the reason in *message, for anything that is not a valid record of this schema version.
fw::app::StoredRecord load_parameter_file(const std::string& path, fw::app::ParameterRecord* record,
                                          std::string* message);
bool store_parameter_file(const std::string& path, const fw::app::ParameterRecord& record, std::string* error);

class LinuxPort final : public fw::app::BoardPort {
 public:
  static constexpr std::size_t kRingFrames = 4096;

  LinuxPort(hal::CanBus* system, hal::CanBus* plant, const hal::Clock* clock, LinuxPortSettings settings);

  uint64_t now_us() override;
  void read_sensors(fw::app::SensorReadings* readings) override;
  void write_valves(const float command[2]) override;
  bool receive_system_frame(protocol::CanFrame* frame) override;
  // Every waiting frame, as before the boards' bound: a Linux tick has no instruction budget, and the socket
  // drops what is not read, so under a flood (integration.nodes_can_utils) a bound of 2 a tick left an
  // emergency stop waiting behind thousands of frames.
  uint32_t system_frames_per_tick() override { return std::numeric_limits<uint32_t>::max(); }
  bool send_system_frame(const protocol::CanFrame& frame) override;
  bool receive_plant_frame(protocol::CanFrame* frame) override;
  bool send_plant_frame(const protocol::CanFrame& frame) override;
  void request_mpc() override { mpc_requested_ = true; }
  void kick_watchdog() override { ++counters_.watchdog_kicks; }
  fw::app::StoredRecord load_parameters(fw::app::ParameterRecord* record) override;
  bool store_parameters(const fw::app::ParameterRecord& record) override;
  uint32_t work_counter() override;
  uint32_t work_per_count() override { return 1; }
  uint32_t work_per_second() override { return 1000000000u; }
  void system_frame_handled(const protocol::CanFrame& frame, joint::FrameOutcome outcome, uint64_t now_us) override;

  // The loop's side.
  // Reads what the two buses hold into the rings.
  void pump();
  // lockstep_tick frames of the plant node pumped and not yet taken by an inner tick.
  int lockstep_ticks_queued() const { return lockstep_ticks_queued_; }
  // True once after request_mpc(): the loop runs JointApp::mpc_work().
  bool take_mpc_request() {
    const bool r = mpc_requested_;
    mpc_requested_ = false;
    return r;
  }
  // now_us() continues from time_us at the clock's present reading (0 at construction).
  void start_clock_at(uint64_t time_us);
  // Told of each refused command frame (the node's trace).
  void on_refused(std::function<void(const protocol::CanFrame&, uint64_t now_us)> sink) { refused_ = std::move(sink); }

  const LinuxPortCounters& counters() const { return counters_; }
  uint32_t ring_frames_dropped() const { return system_ring_.dropped() + plant_ring_.dropped(); }

 private:
  bool is_lockstep_tick(const protocol::CanFrame& frame) const;

  hal::CanBus* system_;
  hal::CanBus* plant_;
  const hal::Clock* clock_;
  LinuxPortSettings settings_;
  fw::app::FrameRing<kRingFrames> system_ring_;
  fw::app::FrameRing<kRingFrames> plant_ring_;
  int lockstep_ticks_queued_ = 0;
  bool mpc_requested_ = false;
  int64_t origin_ns_ = 0;
  uint64_t origin_us_ = 0;
  uint64_t last_us_ = 0;
  std::function<void(const protocol::CanFrame&, uint64_t)> refused_;
  LinuxPortCounters counters_;
};

}  // namespace softjoint::nodes
