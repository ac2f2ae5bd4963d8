#include "bus_endpoint.hpp"

#include "operator_frames.hpp"
#include "softjoint/hal/linux/monotonic_clock.hpp"
#include "softjoint/protocol/messages.hpp"

namespace softjoint::nodes {

namespace proto = protocol;

void BusControllerEndpoint::fail(const std::string& what) {
  if (!failed_) error_ = what;
  failed_ = true;
}

void BusControllerEndpoint::send_system(const proto::CanFrame& frame) {
  if (failed_) return;
  const hal::CanStatus s = system_->send(frame, timeout_ns_);
  if (s != hal::CanStatus::kOk) return fail(std::string("system bus send: ") + hal::to_string(s));
  ++own_frames_pending_;
  ++frames_sent_;
}

void BusControllerEndpoint::send_plant(const proto::CanFrame& frame) {
  if (failed_) return;
  const hal::CanStatus s = plant_->send(frame, timeout_ns_);
  if (s != hal::CanStatus::kOk) return fail(std::string("plant bus send: ") + hal::to_string(s));
  ++frames_sent_;
}

joint::CommandStatus BusControllerEndpoint::command(const closed_loop::OperatorEvent& event, uint64_t) {
  proto::CanFrame f;
  if (!operator_event_frame(event, node_, &f)) return joint::CommandStatus::kRefusedOutOfRange;
  send_system(f);
  return joint::CommandStatus::kAccepted;
}

void BusControllerEndpoint::operator_alive(uint64_t) {
  proto::OperatorHeartbeat hb;
  hb.counter = heartbeat_counter_++;
  proto::CanFrame f;
  if (proto::encode(node_, hb, &f) == proto::EncodeStatus::kOk) send_system(f);
}

// Heartbeat and telemetry of the joint: the quantized status the log shows until the trace is merged.
void BusControllerEndpoint::note_system_frame(const proto::CanFrame& frame) {
  proto::Message m;
  if (proto::decode(frame, node_, &m) != proto::DecodeStatus::kOk) return;
  switch (m.kind) {
    case proto::MessageKind::kHeartbeat:
      status_.state = static_cast<joint::JointState>(m.heartbeat.state);
      status_.mode = static_cast<joint::ControlMode>(m.heartbeat.mode);
      status_.latched_faults = static_cast<uint16_t>(m.heartbeat.error_bits);
      break;
    case proto::MessageKind::kTelemetryState:
      status_.theta_rad = m.telemetry_state.theta_rad;
      status_.thetadot_rad_per_s = m.telemetry_state.thetadot_rad_per_s;
      status_.pressure_kPa[0] = m.telemetry_state.pressure_0_kPa;
      status_.pressure_kPa[1] = m.telemetry_state.pressure_1_kPa;
      break;
    case proto::MessageKind::kTelemetryControl:
      status_.desired_pressure_kPa[0] = m.telemetry_control.pressure_d0_kPa;
      status_.desired_pressure_kPa[1] = m.telemetry_control.pressure_d1_kPa;
      status_.mpc_iterations = m.telemetry_control.mpc_iterations;
      break;
    case proto::MessageKind::kSetpoint:  // our own setpoint coming back: the goal as sent
      status_.theta_goal_rad = m.setpoint.theta_goal_rad;
      status_.stiffness_pressure_kPa = m.setpoint.stiffness_pressure_kPa;
      break;
    default:
      break;
  }
}

namespace {
bool is_operator_frame(const proto::CanFrame& f) {
  switch (proto::command_of(f.id)) {
    case proto::EmergencyStop::kCommand:
    case proto::ArmRequest::kCommand:
    case proto::SetMode::kCommand:
    case proto::Setpoint::kCommand:
    case proto::DirectPressure::kCommand:
    case proto::VersionRequest::kCommand:
    case proto::ParamRequest::kCommand:
    case proto::OperatorHeartbeat::kCommand:
      return true;
    default:
      return false;
  }
}
}  // namespace

hal::CanStatus BusControllerEndpoint::receive(hal::CanBus* bus, proto::CanFrame* f) {
  if (!spin_) return bus->receive(f, nullptr, timeout_ns_);
  hal::MonotonicClock clock;
  const int64_t give_up = clock.now_ns() + timeout_ns_;
  for (;;) {
    const hal::CanStatus s = bus->receive(f, nullptr, 0);
    if (s != hal::CanStatus::kTimeout) return s;
    if (clock.now_ns() > give_up) return s;
  }
}

bool BusControllerEndpoint::wait_own_frames() {
  while (own_frames_pending_ > 0 && !failed_) {
    proto::CanFrame f;
    const hal::CanStatus s = receive(system_, &f);
    if (s != hal::CanStatus::kOk) {
      fail(std::string("system bus: own frame not seen back: ") + hal::to_string(s));
      return false;
    }
    note_system_frame(f);
    if (is_operator_frame(f) && proto::node_of(f.id) == node_) --own_frames_pending_;
  }
  return !failed_;
}

joint::TickOutputs BusControllerEndpoint::tick(const joint::TickInputs& in) {
  joint::TickOutputs out;  // vent, unless the controller answers
  if (failed_ || !wait_own_frames()) return out;
  proto::CanFrame f;
  if (in.pressure_fresh) {
    proto::PressureSample p;
    p.pressure_0_kPa = in.pressure_kPa[0];
    p.pressure_1_kPa = in.pressure_kPa[1];
    // A NaN sample cannot be encoded (the codec refuses it): the controller sees a missing sample instead.
    if (proto::encode(node_, p, &f) == proto::EncodeStatus::kOk) send_plant(f);
  }
  if (in.imu_fresh) {
    proto::ImuAccel a;
    a.accel_x_m_per_s2 = in.imu.accel_x_m_per_s2;
    a.accel_y_m_per_s2 = in.imu.accel_y_m_per_s2;
    proto::ImuGyro g;
    g.gyro_z_rad_per_s = in.imu.gyro_z_rad_per_s;
    proto::CanFrame fa, fg;
    if (proto::encode(node_, a, &fa) == proto::EncodeStatus::kOk &&
        proto::encode(node_, g, &fg) == proto::EncodeStatus::kOk) {
      send_plant(fa);
      send_plant(fg);
    }
  }
  proto::LockstepTick t;
  t.sequence = sequence_++;
  t.time_us = static_cast<uint32_t>(in.now_us);
  if (proto::encode(node_, t, &f) != proto::EncodeStatus::kOk) {
    fail("lockstep_tick cannot be encoded");
    return out;
  }
  send_plant(f);
  while (!failed_) {
    const hal::CanStatus s = receive(plant_, &f);
    if (s != hal::CanStatus::kOk) {
      fail(std::string("no valve_command from the controller: ") + hal::to_string(s));
      break;
    }
    proto::ValveCommand v;
    if (proto::decode(f, node_, &v) != proto::DecodeStatus::kOk) continue;
    out.valve_command[0] = v.valve_0;
    out.valve_command[1] = v.valve_1;
    break;
  }
  // The joint's heartbeat and telemetry of this tick (and our own frames of the next are not sent yet).
  while (system_->receive(&f, nullptr, 0) == hal::CanStatus::kOk) note_system_frame(f);
  return out;
}

}  // namespace softjoint::nodes
