#include "softjoint/joint/joint_node.hpp"

#include <cmath>

#include "softjoint/joint/operator_command.hpp"
#include "softjoint/joint/parameter_table.hpp"

namespace softjoint::joint {
namespace {

namespace proto = protocol;
using proto::MessageKind;

// Telemetry saturates at its signal's range rather than being dropped: a value at the rail still says "large".
float clamp_to(float value, float lo, float hi) {
  if (!(value >= lo)) return std::isnan(value) ? value : lo;
  return value > hi ? hi : value;
}

bool is_plant_message(MessageKind kind) {
  return kind == MessageKind::kValveCommand || kind == MessageKind::kPressureSample ||
         kind == MessageKind::kImuAccel || kind == MessageKind::kImuGyro || kind == MessageKind::kLockstepTick;
}

// Messages the joint itself sends; seen on the bus they are another joint's or our own echo.
bool is_joint_message(MessageKind kind) {
  return kind == MessageKind::kHeartbeat || kind == MessageKind::kTelemetryState ||
         kind == MessageKind::kTelemetryControl || kind == MessageKind::kVersionReply ||
         kind == MessageKind::kParamResponse || kind == MessageKind::kCommandAck;
}

// The operator's commands that command_ack answers (operator_heartbeat and version_request are not among them).
bool is_acknowledged_command(uint8_t command) {
  return command == proto::EmergencyStop::kCommand || command == proto::ArmRequest::kCommand ||
         command == proto::SetMode::kCommand || command == proto::Setpoint::kCommand ||
         command == proto::SetpointStiffness::kCommand || command == proto::DirectPressure::kCommand ||
         command == proto::ParamRequest::kCommand;
}

bool is_plain_emergency_stop(const proto::CanFrame& f) {
  if (f.dlc != proto::kMaxClassicCanPayload) return false;
  for (uint8_t b : f.data) {
    if (b != 0) return false;
  }
  return true;
}

proto::AckReason ack_reason(CommandStatus status) {
  switch (status) {
    case CommandStatus::kAccepted: return proto::AckReason::kAccepted;
    case CommandStatus::kRefusedFaultLatched: return proto::AckReason::kFaultLatched;
    case CommandStatus::kRefusedNotArmed: return proto::AckReason::kNotArmed;
    case CommandStatus::kRefusedBooting: return proto::AckReason::kBooting;
    case CommandStatus::kRefusedInvalidMode: return proto::AckReason::kInvalidMode;
    case CommandStatus::kRefusedFaultStillActive: return proto::AckReason::kFaultStillActive;
    case CommandStatus::kRefusedArmed: return proto::AckReason::kArmed;
    case CommandStatus::kRefusedOutOfRange: return proto::AckReason::kOutOfRange;
  }
  return proto::AckReason::kOutOfRange;
}

proto::AckReason ack_reason(proto::ParamStatus status) {
  switch (status) {
    case proto::ParamStatus::kOk: return proto::AckReason::kAccepted;
    case proto::ParamStatus::kUnknownId: return proto::AckReason::kUnknownParam;
    case proto::ParamStatus::kOutOfRange: return proto::AckReason::kOutOfRange;
    case proto::ParamStatus::kNotInteger: return proto::AckReason::kNotInteger;
    case proto::ParamStatus::kBusyArmed: return proto::AckReason::kArmed;
    case proto::ParamStatus::kReadOnly: return proto::AckReason::kReadOnly;
    case proto::ParamStatus::kBadOp: return proto::AckReason::kBadOp;
    case proto::ParamStatus::kMalformed: return proto::AckReason::kMalformed;
  }
  return proto::AckReason::kMalformed;
}

proto::MpcStatus telemetry_mpc_status(const ControllerStatus& s) {
  const bool mpc_mode = s.mode == ControlMode::kPositionStiffnessMpc || s.mode == ControlMode::kBaselineMpc;
  if (!mpc_mode || s.state != JointState::kClosedLoop) return proto::MpcStatus::kNotRun;
  switch (s.mpc_status) {
    case control::mpc::SolveStatus::kSolved: return proto::MpcStatus::kSolved;
    case control::mpc::SolveStatus::kIterationCap: return proto::MpcStatus::kIterationCap;
    case control::mpc::SolveStatus::kNumericalTrouble: return proto::MpcStatus::kNumericalTrouble;
    case control::mpc::SolveStatus::kNotConfigured: return proto::MpcStatus::kNotConfigured;
  }
  return proto::MpcStatus::kNotRun;
}

constexpr uint32_t kMaxTelemetryRateHz = 1000;  // one telemetry pair per 1 kHz tick at most

}  // namespace

const char* to_string(JointNodeSettingsStatus status) {
  switch (status) {
    case JointNodeSettingsStatus::kOk: return "ok";
    case JointNodeSettingsStatus::kBadNodeId: return "node id outside 1..55";
    case JointNodeSettingsStatus::kBadTelemetryRate: return "telemetry rate above the parameter's limit";
    case JointNodeSettingsStatus::kBadHeartbeatPeriod: return "heartbeat period is 0";
    case JointNodeSettingsStatus::kBadResetCause: return "reset cause is not a ResetCause";
  }
  return "unknown";
}

JointNodeSettingsStatus validate(const JointNodeSettings& s) {
  if (!proto::is_valid_node(s.node_id)) return JointNodeSettingsStatus::kBadNodeId;
  const ParameterDef* rate = find_parameter(param_id::kTelemetryRateHz);
  if (s.telemetry_rate_hz > kMaxTelemetryRateHz ||
      (rate != nullptr && static_cast<double>(s.telemetry_rate_hz) > rate->max)) {
    return JointNodeSettingsStatus::kBadTelemetryRate;
  }
  if (s.heartbeat_period_us == 0) return JointNodeSettingsStatus::kBadHeartbeatPeriod;
  if (static_cast<uint8_t>(s.reset_cause) >= proto::kResetCauseCount) return JointNodeSettingsStatus::kBadResetCause;
  return JointNodeSettingsStatus::kOk;
}

const char* to_string(FrameOutcome outcome) {
  switch (outcome) {
    case FrameOutcome::kAccepted: return "accepted";
    case FrameOutcome::kIgnored: return "ignored";
    case FrameOutcome::kMalformed: return "malformed";
    case FrameOutcome::kUnknown: return "unknown";
    case FrameOutcome::kRefused: return "refused";
    case FrameOutcome::kWrongBus: return "wrong bus";
  }
  return "unknown";
}

ConfigError JointNode::boot(const ControllerConfig& config, const JointNodeSettings& settings) {
  if (validate(settings) != JointNodeSettingsStatus::kOk) {
    controller_->fail_boot();
    return ConfigError::kLimits;
  }
  settings_ = settings;
  plant_node_id_ = settings.node_id;
  const ConfigError error = controller_->configure(config);
  if (error == ConfigError::kOk) {
    boot_stiffness_ = config.stiffness_limits;
  } else {
    controller_->fail_boot();
  }
  return error;
}

FrameOutcome JointNode::on_system_frame(const proto::CanFrame& frame, uint64_t now_us) {
  ++counters_.frames_received;
  const bool for_this_node = !proto::is_reserved_id(frame.id) && proto::node_of(frame.id) == settings_.node_id;
  // The emergency stop acts on its id alone: an operator (or a tool) that sends it with no payload, or garbage in
  // it, still means stop. Such a stop is counted as odd.
  if (for_this_node && proto::command_of(frame.id) == proto::EmergencyStop::kCommand) {
    if (!is_plain_emergency_stop(frame)) ++counters_.odd_emergency_stops;
    proto::Message stop;
    stop.kind = MessageKind::kEmergencyStop;
    CommandStatus status = CommandStatus::kAccepted;
    apply_operator_command(controller_, stop, now_us, &status);
    return finish(count_command(status, frame, MessageKind::kEmergencyStop));
  }
  proto::Message message;
  const proto::DecodeStatus status = proto::decode(frame, proto::kAnyNode, &message);
  if (status != proto::DecodeStatus::kOk) {
    counters_.last_decode_status = status;
    if (status == proto::DecodeStatus::kUnknownId) {
      ++counters_.unknown_frames;
      return finish(FrameOutcome::kUnknown);
    }
    ++counters_.malformed_frames;
    if (for_this_node && is_acknowledged_command(proto::command_of(frame.id))) answer_malformed(frame, status);
    return finish(FrameOutcome::kMalformed);
  }
  if (message.node != settings_.node_id || is_joint_message(message.kind)) {
    ++counters_.ignored_frames;
    return finish(FrameOutcome::kIgnored);
  }
  if (is_plant_message(message.kind)) {
    ++counters_.wrong_bus_frames;
    return finish(FrameOutcome::kWrongBus);
  }
  return finish(handle_command(message, frame, now_us));
}

void JointNode::acknowledge(const proto::CanFrame& frame, proto::AckReason reason) {
  proto::CommandAck ack;
  ack.command = proto::command_of(frame.id);
  ack.detail = frame.dlc > 0 ? frame.data[0] : 0;
  ack.accepted = reason == proto::AckReason::kAccepted;
  ack.reason = reason;
  ack.counter = ack_counter_++;
  proto::CanFrame out;
  // To the id it was sent to, even when it was a node_id set.
  if (queue(proto::encode(proto::node_of(frame.id), ack, &out), out)) ++counters_.acks_sent;
}

FrameOutcome JointNode::answer_malformed(const proto::CanFrame& frame, proto::DecodeStatus status) {
  const uint8_t command = proto::command_of(frame.id);
  if (command == proto::ParamRequest::kCommand) {
    // Read what can be read, so the operator learns which request failed and why.
    ++counters_.param_requests;
    const bool full = frame.dlc == proto::kMaxClassicCanPayload;
    const uint16_t id = frame.dlc >= 3 ? static_cast<uint16_t>(frame.data[1] | (frame.data[2] << 8)) : uint16_t{0};
    const bool op_known = frame.dlc >= 1 && frame.data[0] < proto::kParamOpCount;
    const proto::ParamStatus verdict = !full       ? proto::ParamStatus::kMalformed
                                       : !op_known ? proto::ParamStatus::kBadOp
                                                   : proto::ParamStatus::kOutOfRange;  // NaN, inf, beyond 1e9
    const proto::ParamOp op = op_known ? static_cast<proto::ParamOp>(frame.data[0]) : proto::ParamOp::kGet;
    queue_param_response(settings_.node_id, op, id, verdict);
    acknowledge(frame, ack_reason(verdict));
    return FrameOutcome::kMalformed;
  }
  proto::AckReason reason = proto::AckReason::kMalformed;  // the wrong length
  if (status == proto::DecodeStatus::kNotANumber || status == proto::DecodeStatus::kOutOfRange) {
    reason = command == proto::SetMode::kCommand ? proto::AckReason::kInvalidMode : proto::AckReason::kOutOfRange;
  }
  acknowledge(frame, reason);
  return FrameOutcome::kMalformed;
}

FrameOutcome JointNode::count_command(CommandStatus status, const proto::CanFrame& frame, MessageKind kind) {
  acknowledge(frame, ack_reason(status));
  if (status == CommandStatus::kAccepted) {
    ++counters_.commands_accepted;
    return FrameOutcome::kAccepted;
  }
  ++counters_.commands_refused;
  counters_.last_command_status = status;
  counters_.last_refused_kind = kind;
  return FrameOutcome::kRefused;
}

FrameOutcome JointNode::handle_command(const proto::Message& m, const proto::CanFrame& f, uint64_t now_us) {
  CommandStatus status = CommandStatus::kAccepted;
  if (m.kind == MessageKind::kOperatorHeartbeat) {
    // Not acknowledged: ten a second would only load the bus.
    apply_operator_command(controller_, m, now_us, &status);
    ++counters_.commands_accepted;
    return FrameOutcome::kAccepted;
  }
  if (apply_operator_command(controller_, m, now_us, &status)) return count_command(status, f, m.kind);
  switch (m.kind) {
    case MessageKind::kVersionRequest: {
      proto::Message reply;
      reply.kind = MessageKind::kVersionReply;
      reply.node = settings_.node_id;
      reply.version_reply.protocol_major = proto::kProtocolVersionMajor;
      reply.version_reply.protocol_minor = proto::kProtocolVersionMinor;
      reply.version_reply.firmware_major = settings_.firmware_major;
      reply.version_reply.firmware_minor = settings_.firmware_minor;
      reply.version_reply.firmware_patch = settings_.firmware_patch;
      reply.version_reply.param_schema = proto::kParamSchemaVersion;
      queue(reply);
      return FrameOutcome::kAccepted;
    }
    case MessageKind::kParamRequest:
      acknowledge(f, ack_reason(answer_param(m.param_request)));
      return FrameOutcome::kAccepted;
    default:
      break;
  }
  ++counters_.ignored_frames;  // not reachable: every operator message is handled above
  return FrameOutcome::kIgnored;
}

// Runs four times every tick (pressure, IMU accel and gyro, lockstep tick): each of the plant's streams is decoded
// into its own message, not through the 152-byte Message of the generic decoder (the same decoder underneath,
// so the same statuses); any other frame takes the generic path, which says what it is.
FrameOutcome JointNode::on_plant_frame(const proto::CanFrame& frame) {
  ++counters_.frames_received;
  proto::DecodeStatus status = proto::DecodeStatus::kOk;
  switch (proto::command_of(frame.id)) {
    case proto::PressureSample::kCommand: {
      proto::PressureSample m;
      status = proto::decode(frame, plant_node_id_, &m);
      if (status != proto::DecodeStatus::kOk) break;
      pressure_kPa_[0] = m.pressure_0_kPa;
      pressure_kPa_[1] = m.pressure_1_kPa;
      pressure_fresh_ = true;
      return finish(FrameOutcome::kAccepted);
    }
    case proto::ImuAccel::kCommand: {
      proto::ImuAccel m;
      status = proto::decode(frame, plant_node_id_, &m);
      if (status != proto::DecodeStatus::kOk) break;
      imu_.accel_x_m_per_s2 = m.accel_x_m_per_s2;
      imu_.accel_y_m_per_s2 = m.accel_y_m_per_s2;
      accel_fresh_ = true;
      return finish(FrameOutcome::kAccepted);
    }
    case proto::ImuGyro::kCommand: {
      proto::ImuGyro m;
      status = proto::decode(frame, plant_node_id_, &m);
      if (status != proto::DecodeStatus::kOk) break;
      imu_.gyro_z_rad_per_s = m.gyro_z_rad_per_s;
      gyro_fresh_ = true;
      return finish(FrameOutcome::kAccepted);
    }
    case proto::LockstepTick::kCommand: {
      proto::LockstepTick m;
      status = proto::decode(frame, plant_node_id_, &m);
      if (status != proto::DecodeStatus::kOk) break;
      lockstep_pending_ = true;
      lockstep_sequence_ = m.sequence;
      lockstep_time_us_ = m.time_us;
      return finish(FrameOutcome::kAccepted);
    }
    default:
      return on_other_plant_frame(frame);
  }
  return plant_decode_failure(status);
}

FrameOutcome JointNode::on_other_plant_frame(const proto::CanFrame& frame) {
  proto::Message m;
  const proto::DecodeStatus status = proto::decode(frame, plant_node_id_, &m);
  if (status != proto::DecodeStatus::kOk) return plant_decode_failure(status);
  if (m.kind == MessageKind::kValveCommand) {
    ++counters_.ignored_frames;  // our own output (or another controller's)
    return finish(FrameOutcome::kIgnored);
  }
  ++counters_.wrong_bus_frames;
  return finish(FrameOutcome::kWrongBus);
}

FrameOutcome JointNode::plant_decode_failure(proto::DecodeStatus status) {
  counters_.last_decode_status = status;
  if (status == proto::DecodeStatus::kUnknownId) {
    ++counters_.unknown_frames;
    return finish(FrameOutcome::kUnknown);
  }
  if (status == proto::DecodeStatus::kWrongNode) {
    ++counters_.ignored_frames;
    return finish(FrameOutcome::kIgnored);
  }
  ++counters_.malformed_frames;
  return finish(FrameOutcome::kMalformed);
}

bool JointNode::take_lockstep_tick(uint32_t* sequence, uint32_t* time_us) {
  if (!lockstep_pending_) return false;
  lockstep_pending_ = false;
  if (sequence != nullptr) *sequence = lockstep_sequence_;
  if (time_us != nullptr) *time_us = lockstep_time_us_;
  return true;
}

TickInputs JointNode::take_tick_inputs(uint64_t now_us) {
  TickInputs in;
  in.now_us = now_us;
  in.pressure_fresh = pressure_fresh_;
  in.pressure_kPa[0] = pressure_kPa_[0];
  in.pressure_kPa[1] = pressure_kPa_[1];
  in.imu_fresh = accel_fresh_ && gyro_fresh_;
  in.imu = imu_;
  pressure_fresh_ = false;
  // Half an IMU sample waits for its other half (the two frames of one sample may straddle a tick).
  if (in.imu_fresh) accel_fresh_ = gyro_fresh_ = false;
  return in;
}

TickOutputs JointNode::tick(const TickInputs& inputs) {
  const TickOutputs out = controller_->tick(inputs);
  after_tick(out, inputs.now_us);
  return out;
}

TickOutputs JointNode::tick_split(const TickInputs& inputs, const MpcResult* arrived, MpcRequest* request) {
  const TickOutputs out = controller_->tick_inner(inputs, arrived, request);
  after_tick(out, inputs.now_us);
  return out;
}

void JointNode::after_tick(const TickOutputs& out, uint64_t now) {
  ++counters_.ticks;
  last_tick_ran_mpc_ = out.mpc_ran;
  if (!schedule_started_) {
    schedule_started_ = true;
    next_heartbeat_us_ = now;
    next_telemetry_us_ = now;
  }
  if (restart_telemetry_) {
    restart_telemetry_ = false;
    next_telemetry_us_ = now;
  }
  const bool heartbeat_due = now >= next_heartbeat_us_;
  const bool telemetry_due = settings_.telemetry_rate_hz > 0 && now >= next_telemetry_us_;
  if (!heartbeat_due && !telemetry_due) return;
  const ControllerStatus status = controller_->status();  // one for both frames
  if (heartbeat_due) {
    queue_heartbeat(status);
    next_heartbeat_us_ += settings_.heartbeat_period_us;
    // After a long stall keep the period from now instead of sending a burst of late heartbeats.
    if (next_heartbeat_us_ <= now) next_heartbeat_us_ = now + settings_.heartbeat_period_us;
  }
  if (telemetry_due) {
    const uint64_t period_us = 1000000u / settings_.telemetry_rate_hz;
    queue_telemetry(status);
    next_telemetry_us_ += period_us;
    if (next_telemetry_us_ <= now) next_telemetry_us_ = now + period_us;
  }
}

void JointNode::report_loop_timing(float last_tick_compute_s, bool overrun) {
  if (last_tick_ran_mpc_) {
    last_compute_s_ = last_tick_compute_s;
    solve_timed_since_telemetry_ = true;
  }
  if (overrun) {
    overrun_since_heartbeat_ = true;
    ++counters_.overruns;
  }
}

bool JointNode::valve_command_frame(const TickOutputs& outputs, proto::CanFrame* frame) const {
  proto::ValveCommand v;
  v.valve_0 = outputs.valve_command[0];
  v.valve_1 = outputs.valve_command[1];
  return proto::encode(plant_node_id_, v, frame) == proto::EncodeStatus::kOk;
}

// The periodic frames are encoded from their own messages (not a Message, whose 152 bytes would be cleared for
// each): they go out every 10 ms, and the heartbeat's tick is the inner loop's longest.
void JointNode::queue_heartbeat(const ControllerStatus& s) {
  proto::Heartbeat m;
  m.state = static_cast<proto::JointState>(s.state);
  m.mode = static_cast<proto::ControlMode>(s.mode);
  m.error_bits = s.latched_faults;
  m.loop_overrun = overrun_since_heartbeat_;
  m.mpc_budget_exhausted = s.mpc_budget_exhausted != budget_exhausted_at_heartbeat_;
  budget_exhausted_at_heartbeat_ = s.mpc_budget_exhausted;
  m.counter = heartbeat_counter_++;
  m.reset_cause = settings_.reset_cause;
  m.stored_params = stored_params_;
  overrun_since_heartbeat_ = false;
  proto::CanFrame frame;
  if (queue(proto::encode(settings_.node_id, m, &frame), frame)) ++counters_.heartbeats_sent;
}

void JointNode::queue_telemetry(const ControllerStatus& s) {
  proto::TelemetryState state;
  state.theta_rad = clamp_to(s.theta_rad, -3.2768f, 3.2767f);
  state.thetadot_rad_per_s = clamp_to(s.thetadot_rad_per_s, -32.768f, 32.767f);
  state.pressure_0_kPa = clamp_to(s.pressure_kPa[0], -327.68f, 327.67f);
  state.pressure_1_kPa = clamp_to(s.pressure_kPa[1], -327.68f, 327.67f);
  proto::CanFrame frame;
  queue(proto::encode(settings_.node_id, state, &frame), frame);
  proto::TelemetryControl control;
  control.pressure_d0_kPa = clamp_to(s.desired_pressure_kPa[0], -327.68f, 327.67f);
  control.pressure_d1_kPa = clamp_to(s.desired_pressure_kPa[1], -327.68f, 327.67f);
  control.mpc_status = telemetry_mpc_status(s);
  control.mpc_iterations =
      static_cast<uint8_t>(s.mpc_iterations < 0 ? 0 : (s.mpc_iterations > 255 ? 255 : s.mpc_iterations));
  // A period without a solve reports 0, not the last solve's time (which may be long ago, in another mode).
  control.solve_time_s = solve_timed_since_telemetry_ ? clamp_to(last_compute_s_, 0.0f, 0.065535f) : 0.0f;
  solve_timed_since_telemetry_ = false;
  if (queue(proto::encode(settings_.node_id, control, &frame), frame)) ++counters_.telemetry_sent;
}

bool JointNode::queue(const proto::Message& message) {
  proto::CanFrame frame;
  return queue(proto::encode(message, &frame), frame);
}

bool JointNode::queue(proto::EncodeStatus encoded, const proto::CanFrame& frame) {
  if (encoded != proto::EncodeStatus::kOk) {
    ++counters_.encode_errors;
    return false;
  }
  if (tx_count_ == kTxCapacity) {
    ++counters_.tx_overflows;
    return false;
  }
  tx_[(tx_head_ + tx_count_) % kTxCapacity] = frame;
  ++tx_count_;
  return true;
}

bool JointNode::pop_tx(proto::CanFrame* frame) {
  if (tx_count_ == 0 || frame == nullptr) return false;
  *frame = tx_[tx_head_];
  tx_head_ = (tx_head_ + 1) % kTxCapacity;
  --tx_count_;
  return true;
}

// ---- Parameters ----------------------------------------------------------------------------------------------

bool JointNode::get_param(uint16_t id, float* value) const {
  const ParameterDef* def = find_parameter(id);
  if (def == nullptr) return false;
  double v = 0.0;
  if (def->fills_config()) {
    v = def->get(controller_->config());
  } else if (id == param_id::kNodeId) {
    v = settings_.node_id;
  } else if (id == param_id::kTelemetryRateHz) {
    v = settings_.telemetry_rate_hz;
  } else if (id == param_id::kFirmwareBuild) {
    v = settings_.firmware_build;
  } else {
    return false;  // not reachable: every node parameter is handled above (joint_node_test reads them all)
  }
  if (value != nullptr) *value = static_cast<float>(v);
  return true;
}

proto::ParamStatus JointNode::set_param(uint16_t id, float value) {
  const ParameterDef* def = find_parameter(id);
  if (def == nullptr) return proto::ParamStatus::kUnknownId;
  const double d = static_cast<double>(value);
  const proto::ParamStatus table = check_parameter_set(*def, d, controller_->state_machine().armed());
  if (table != proto::ParamStatus::kOk) return table;

  // Node-only parameters: the controller is not involved, but the armed rule above still applies.
  if (!def->fills_config()) {
    if (id == param_id::kNodeId) {
      settings_.node_id = static_cast<uint8_t>(value);
      return proto::ParamStatus::kOk;
    }
    if (id == param_id::kTelemetryRateHz) {
      settings_.telemetry_rate_hz = static_cast<uint32_t>(value);
      restart_telemetry_ = true;  // telemetry from the next tick at the new rate; the heartbeat keeps its period
      return proto::ParamStatus::kOk;
    }
    return proto::ParamStatus::kReadOnly;  // not reachable: the table marks the rest read-only
  }

  // The controller's configuration is the controller's: a modified copy goes through configure().
  ControllerConfig c = controller_->config();
  def->set(&c, d);
  if (id == param_id::kPressureMinKPa || id == param_id::kPressureMaxKPa) carry_bladder_limits(&c);
  const ConfigError error = controller_->configure(c);
  if (error == ConfigError::kArmed) {
    counters_.last_config_error = error;
    return proto::ParamStatus::kBusyArmed;
  }
  if (error != ConfigError::kOk) {
    counters_.last_config_error = error;
    return proto::ParamStatus::kOutOfRange;
  }
  return proto::ParamStatus::kOk;
}

// The bladder limits bound the MPC's inputs and the stiffness targets alike, both ends; the P_S range is the
// boot's range cut to them (so a limit lowered and raised again gives the boot's range back).
void JointNode::carry_bladder_limits(ControllerConfig* c) const {
  control::StiffnessLimits& s = c->stiffness_limits;
  const double lo = c->mpc_limits.pressure_min_kPa;
  const double hi = c->mpc_limits.pressure_max_kPa;
  s.pressure_min_kPa = lo;
  s.pressure_max_kPa = hi;
  const double boot_min = boot_stiffness_.stiffness_pressure_min_kPa;
  const double boot_max = boot_stiffness_.stiffness_pressure_max_kPa;
  s.stiffness_pressure_min_kPa = boot_min < lo ? lo : boot_min;
  s.stiffness_pressure_max_kPa = boot_max > hi ? hi : boot_max;
}

proto::ParamStatus JointNode::answer_param(const proto::ParamRequest& request) {
  ++counters_.param_requests;
  const uint8_t node = settings_.node_id;  // answered under the id the request was sent to, even for node_id
  proto::ParamStatus status = proto::ParamStatus::kOk;
  if (request.op == proto::ParamOp::kSet) {
    status = set_param(request.param_id, request.value);
  } else if (request.op != proto::ParamOp::kGet) {
    status = proto::ParamStatus::kBadOp;  // not reachable: decode checks the enum
  }
  queue_param_response(node, request.op, request.param_id, status);
  return get_param(request.param_id, nullptr) ? status : proto::ParamStatus::kUnknownId;
}

void JointNode::queue_param_response(uint8_t node, proto::ParamOp op, uint16_t id, proto::ParamStatus status) {
  proto::Message reply;
  reply.kind = MessageKind::kParamResponse;
  reply.node = node;
  reply.param_response.op = op;
  reply.param_response.param_id = id;
  float value = 0.0f;
  if (!get_param(id, &value)) {
    if (status == proto::ParamStatus::kOk) status = proto::ParamStatus::kUnknownId;
    value = 0.0f;
  }
  reply.param_response.status = status;
  reply.param_response.value = value;
  if (status != proto::ParamStatus::kOk) ++counters_.param_refused;
  queue(reply);
}

}  // namespace softjoint::joint
