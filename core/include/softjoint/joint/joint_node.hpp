#pragma once
// The joint on the CAN bus: turns received system-bus frames into JointController commands and produces the
// frames the joint sends (heartbeat, telemetry, version reply, parameter responses). For the simulated board it
// also speaks the plant I/O bus: pressure and IMU frames become the next tick's TickInputs, the tick's valve
// commands become a valve_command frame.
//
// The same object runs in the Linux controller node and in the firmware: fixed memory (a small ring of outgoing
// frames), no heap, no clock reads -- every call carries the time in microseconds on the caller's clock. Bad
// input is data: garbage, unknown or refused frames are counted (JointNodeCounters), never a crash.
//
// Every operator command for this node is answered with a command_ack (accepted, or refused with the reason), also
// a malformed one; every param_request with a param_response. The emergency stop acts on its id alone, whatever the
// frame's length and payload. Arming starts from a hold (JointController::arm). node_id renumbers the system bus
// only: the plant I/O bus keeps the node id of the boot (it is the board's wiring).
//
// Parameters (param_request get/set) go through the one parameter table (parameter_table.hpp): its compiled limits
// are checked first (check_parameter_set), then a modified copy of the controller's configuration goes through
// JointController::configure, which refuses it while armed and checks it against FirmwareLimits again. Nothing is
// changed unless both agree. The node keeps no copy of the configuration: a get reads the controller's.

#include <cstddef>
#include <cstdint>

#include "softjoint/joint/controller_config.hpp"
#include "softjoint/joint/joint_controller.hpp"
#include "softjoint/protocol/can_frame.hpp"
#include "softjoint/protocol/messages.hpp"

namespace softjoint::joint {

// What the node needs besides the controller's configuration.
struct JointNodeSettings {
  uint8_t node_id = 1;                // 1..55; frames for other nodes are ignored
  uint32_t telemetry_rate_hz = 100;   // 0 = no telemetry; at most 1000 (one pair per tick)
  uint32_t heartbeat_period_us = 100000;
  uint8_t firmware_major = 0;
  uint8_t firmware_minor = 1;
  uint8_t firmware_patch = 0;
  uint32_t firmware_build = 0;        // read-only parameter 50
  // Why the board's processor last started (its reset flags, read at boot): every heartbeat carries it.
  protocol::ResetCause reset_cause = protocol::ResetCause::kPowerOn;
};

enum class JointNodeSettingsStatus : uint8_t {
  kOk = 0,
  kBadNodeId,         // outside protocol::kNodeMin..kNodeMax
  kBadTelemetryRate,  // above 1000 Hz or above the parameter table's limit
  kBadHeartbeatPeriod, // 0
  kBadResetCause,      // not a protocol::ResetCause
};

const char* to_string(JointNodeSettingsStatus status);
JointNodeSettingsStatus validate(const JointNodeSettings& settings);

// Why a received frame did nothing. The last one is kept with its message kind, for logs and tests.
enum class FrameOutcome : uint8_t {
  kAccepted = 0,      // a command the controller took, a request answered, a sample stored
  kIgnored,           // a valid frame not meant for this node: another node's, or one the joint itself sends
  kMalformed,         // the codec refused it (wrong length, out of range, NaN, reserved id)
  kUnknown,           // no message has this command
  kRefused,           // a valid command the controller refused (see last_command_status)
  kWrongBus,          // a valid message of the other bus (plant I/O on the system bus or the reverse)
};

const char* to_string(FrameOutcome outcome);

struct JointNodeCounters {
  uint32_t frames_received = 0;      // every frame given to on_system_frame / on_plant_frame
  uint32_t commands_accepted = 0;    // operator commands the controller accepted (incl. operator heartbeats)
  uint32_t commands_refused = 0;     // operator commands the controller refused
  uint32_t malformed_frames = 0;     // decode errors other than unknown id / wrong node
  uint32_t unknown_frames = 0;       // unknown command or node 0
  uint32_t ignored_frames = 0;       // other nodes' frames and frames the joint sends
  uint32_t wrong_bus_frames = 0;
  uint32_t param_requests = 0;
  uint32_t param_refused = 0;        // param responses with a status other than kOk
  uint32_t odd_emergency_stops = 0;  // emergency stops obeyed although not 8 zero bytes (a `022#` stop)
  uint32_t acks_sent = 0;            // command_ack frames queued
  uint32_t heartbeats_sent = 0;      // heartbeats queued
  uint32_t telemetry_sent = 0;       // telemetry pairs (state + control) queued
  uint32_t tx_overflows = 0;         // outgoing frames dropped because the ring was full
  uint32_t encode_errors = 0;        // outgoing frames the codec refused (a NaN telemetry value)
  uint32_t overruns = 0;             // loop overruns reported by the caller
  uint32_t ticks = 0;
  protocol::DecodeStatus last_decode_status = protocol::DecodeStatus::kOk;
  CommandStatus last_command_status = CommandStatus::kAccepted;
  protocol::MessageKind last_refused_kind = protocol::MessageKind::kNone;
  ConfigError last_config_error = ConfigError::kOk;  // of the last refused parameter set
};

class JointNode {
 public:
  static constexpr std::size_t kTxCapacity = 32;

  // The controller is owned by the caller and must outlive the node.
  explicit JointNode(JointController* controller) : controller_(controller) {}

  // Validates the settings and configures the controller (the boot). On a refused configuration the boot fails:
  // the joint latches kFaultInvalidParameters and keeps answering on the bus. Returns the controller's verdict
  // (kOk also requires valid settings; invalid settings give kLimits and change nothing).
  ConfigError boot(const ControllerConfig& config, const JointNodeSettings& settings);

  // A frame from the system bus, received at now_us. Commands go to the controller at once.
  FrameOutcome on_system_frame(const protocol::CanFrame& frame, uint64_t now_us);

  // A frame from the plant I/O bus (simulated board only). Pressure and IMU samples are kept for the next
  // tick_inputs(); a lockstep_tick is reported through lockstep_tick_pending().
  FrameOutcome on_plant_frame(const protocol::CanFrame& frame);

  // The lockstep tick received last and not yet taken; false when none. Clears it.
  bool take_lockstep_tick(uint32_t* sequence, uint32_t* time_us);

  // The controller's inputs from the samples received since the last call (fresh flags set for those), at
  // now_us. The IMU is fresh only when both its accel and gyro frames arrived.
  TickInputs take_tick_inputs(uint64_t now_us);

  // Runs one controller tick and queues the periodic frames that are due at inputs.now_us (heartbeat, telemetry).
  TickOutputs tick(const TickInputs& inputs);
  // The same with the controller's split tick (JointController::tick_inner): the firmware's inner tick.
  TickOutputs tick_split(const TickInputs& inputs, const MpcResult* arrived, MpcRequest* request);

  // The caller's loop timing: the computation time of the last tick (telemetry's solve_time_s, when an MPC
  // solve ran in it; 0 in a telemetry period without one) and whether its deadline was missed (the heartbeat's
  // loop_overrun, until it is sent).
  void report_loop_timing(float last_tick_compute_s, bool overrun);
  // What the board did with its stored parameters at boot (the heartbeat's stored_params, in every heartbeat).
  void report_stored_params(protocol::StoredParams stored) { stored_params_ = stored; }

  // The valve_command frame for a tick's outputs (plant I/O bus). False if the codec refused it (NaN).
  bool valve_command_frame(const TickOutputs& outputs, protocol::CanFrame* frame) const;

  // Next outgoing system-bus frame, oldest first; false when none is queued.
  bool pop_tx(protocol::CanFrame* frame);
  std::size_t tx_pending() const { return tx_count_; }

  // Current value of a parameter, as a param get answers it. False for an unknown id.
  bool get_param(uint16_t id, float* value) const;
  // A param set as the bus does it (the status the param_response carries).
  protocol::ParamStatus set_param(uint16_t id, float value);

  const JointNodeCounters& counters() const { return counters_; }
  const JointNodeSettings& settings() const { return settings_; }
  FrameOutcome last_outcome() const { return last_outcome_; }
  const JointController& controller() const { return *controller_; }

 private:
  FrameOutcome handle_command(const protocol::Message& message, const protocol::CanFrame& frame, uint64_t now_us);
  // A command frame for this node the codec refused: answered with a refusal (and a param_response).
  FrameOutcome answer_malformed(const protocol::CanFrame& frame, protocol::DecodeStatus status);
  void acknowledge(const protocol::CanFrame& frame, protocol::AckReason reason);
  FrameOutcome on_other_plant_frame(const protocol::CanFrame& frame);  // not one of the plant's four streams
  FrameOutcome plant_decode_failure(protocol::DecodeStatus status);
  void after_tick(const TickOutputs& out, uint64_t now_us);
  FrameOutcome count_command(CommandStatus status, const protocol::CanFrame& frame, protocol::MessageKind kind);
  protocol::ParamStatus answer_param(const protocol::ParamRequest& request);
  void queue_param_response(uint8_t node, protocol::ParamOp op, uint16_t id, protocol::ParamStatus status);
  void carry_bladder_limits(ControllerConfig* config) const;
  void queue_heartbeat(const ControllerStatus& status);
  void queue_telemetry(const ControllerStatus& status);
  bool queue(const protocol::Message& message);
  // An encoded frame (encoded: its encoder's verdict) into the ring; counts what it refuses.
  bool queue(protocol::EncodeStatus encoded, const protocol::CanFrame& frame);
  FrameOutcome finish(FrameOutcome outcome) {
    last_outcome_ = outcome;
    return outcome;
  }

  JointController* controller_;
  control::StiffnessLimits boot_stiffness_;  // the stiffness limits the joint booted with
  JointNodeSettings settings_;
  uint8_t plant_node_id_ = 1;  // the node id at boot: the plant I/O bus ignores later node_id sets
  uint8_t ack_counter_ = 0;

  protocol::CanFrame tx_[kTxCapacity];
  std::size_t tx_head_ = 0;  // index of the oldest queued frame
  std::size_t tx_count_ = 0;

  // Plant I/O samples since the last take_tick_inputs().
  bool pressure_fresh_ = false;
  bool accel_fresh_ = false;
  bool gyro_fresh_ = false;
  float pressure_kPa_[2] = {0.0f, 0.0f};
  estimation::ImuSample imu_;
  bool lockstep_pending_ = false;
  uint32_t lockstep_sequence_ = 0;
  uint32_t lockstep_time_us_ = 0;

  // Periodic frames.
  bool schedule_started_ = false;
  uint64_t next_heartbeat_us_ = 0;
  uint64_t next_telemetry_us_ = 0;
  bool restart_telemetry_ = false;  // a telemetry rate set: the telemetry schedule starts again at the next tick
  uint8_t heartbeat_counter_ = 0;
  protocol::StoredParams stored_params_ = protocol::StoredParams::kNone;
  bool overrun_since_heartbeat_ = false;
  uint32_t budget_exhausted_at_heartbeat_ = 0;  // ControllerStatus::mpc_budget_exhausted when the last heartbeat went
  float last_compute_s_ = 0.0f;
  bool last_tick_ran_mpc_ = false;
  bool solve_timed_since_telemetry_ = false;  // report_loop_timing saw an MPC tick since the last telemetry

  JointNodeCounters counters_;
  FrameOutcome last_outcome_ = FrameOutcome::kAccepted;
};

}  // namespace softjoint::joint
