#pragma once
// The plant node's side of the lockstep loop: closed_loop::run_lockstep() drives a ControllerEndpoint, and this
// one puts the controller on the other end of two SocketCAN buses. Per tick, in the canonical order of
// lockstep.hpp: the operator's frames (heartbeat, commands) go out on the system bus, then the tick's sensor
// frames and a lockstep_tick on the plant bus; it then waits for the controller's valve_command.
//
// Ordering across the two buses: before the lockstep_tick is sent, every operator frame of the tick is seen
// coming back on the plant node's own system-bus socket (CAN_RAW_RECV_OWN_MSGS). The kernel delivers a frame to
// all sockets of an interface in the same pass, so by then the controller's socket holds it too and the
// controller node, which drains the system bus when the tick arrives, applies it in this tick.
//
// The bus carries no acknowledgement, so command() returns kAccepted; the controller node records refusals in
// its trace. status() is what the heartbeat and telemetry frames said (quantized); the exact values come from
// the controller's trace (controller_trace.hpp).

#include <cstdint>
#include <string>

#include "lockstep.hpp"
#include "softjoint/hal/linux/socketcan_bus.hpp"

namespace softjoint::nodes {

class BusControllerEndpoint final : public closed_loop::ControllerEndpoint {
 public:
  // The system bus must be opened with receive_own_frames.
  BusControllerEndpoint(hal::CanBus* system_bus, hal::CanBus* plant_bus, uint8_t node, int64_t reply_timeout_ns)
      : system_(system_bus), plant_(plant_bus), node_(node), timeout_ns_(reply_timeout_ns) {}

  joint::CommandStatus command(const closed_loop::OperatorEvent& event, uint64_t now_us) override;
  void operator_alive(uint64_t now_us) override;
  joint::TickOutputs tick(const joint::TickInputs& inputs) override;
  joint::ControllerStatus status() const override { return status_; }

  // A send or a wait failed (the controller did not answer within the timeout); the rest of the run vents.
  bool failed() const { return failed_; }
  // Busy-wait (non-blocking receives) instead of sleeping in poll(): with the two nodes on two CPUs no wake-up
  // is needed per frame, which under an emulated (TCG) VM is most of a tick's cost.
  void set_spin(bool spin) { spin_ = spin; }
  const std::string& error() const { return error_; }
  uint64_t frames_sent() const { return frames_sent_; }

 private:
  void send_system(const protocol::CanFrame& frame);
  void send_plant(const protocol::CanFrame& frame);
  void fail(const std::string& what);
  void note_system_frame(const protocol::CanFrame& frame);
  bool wait_own_frames();
  hal::CanStatus receive(hal::CanBus* bus, protocol::CanFrame* frame);

  hal::CanBus* system_;
  hal::CanBus* plant_;
  uint8_t node_;
  int64_t timeout_ns_;
  uint32_t sequence_ = 0;
  uint8_t heartbeat_counter_ = 0;
  int own_frames_pending_ = 0;
  bool failed_ = false;
  bool spin_ = false;
  std::string error_;
  uint64_t frames_sent_ = 0;
  joint::ControllerStatus status_;
};

}  // namespace softjoint::nodes
