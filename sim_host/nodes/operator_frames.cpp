#include "operator_frames.hpp"

#include "lockstep.hpp"
#include "softjoint/protocol/messages.hpp"

namespace softjoint::nodes {

namespace proto = protocol;
using closed_loop::OperatorAction;

bool operator_event_frame(const closed_loop::OperatorEvent& e, uint8_t node, proto::CanFrame* frame) {
  return proto::encode(closed_loop::operator_message(e, node), frame) == proto::EncodeStatus::kOk;
}

bool operator_action_of(const proto::CanFrame& frame, OperatorAction* action) {
  proto::Message m;
  if (proto::decode(frame, &m) != proto::DecodeStatus::kOk) return false;
  switch (m.kind) {
    case proto::MessageKind::kArmRequest:
      *action = m.arm_request.action == proto::ArmAction::kArm      ? OperatorAction::kArm
                : m.arm_request.action == proto::ArmAction::kDisarm ? OperatorAction::kDisarm
                                                                    : OperatorAction::kResetFaults;
      return true;
    case proto::MessageKind::kSetMode: *action = OperatorAction::kSetMode; return true;
    case proto::MessageKind::kSetpoint: *action = OperatorAction::kSetSetpoint; return true;
    case proto::MessageKind::kSetpointStiffness: *action = OperatorAction::kSetSetpointStiffness; return true;
    case proto::MessageKind::kDirectPressure: *action = OperatorAction::kDirectPressures; return true;
    case proto::MessageKind::kEmergencyStop: *action = OperatorAction::kEmergencyStop; return true;
    default: return false;
  }
}

bool quantize_for_bus(closed_loop::Scenario* scenario, uint8_t node) {
  closed_loop::Scenario q = *scenario;
  for (closed_loop::OperatorEvent& e : q.operator_events) {
    proto::CanFrame f;
    if (!operator_event_frame(e, node, &f)) return false;
    proto::Message m;
    if (proto::decode(f, &m) != proto::DecodeStatus::kOk) return false;
    if (m.kind == proto::MessageKind::kSetpointStiffness) {
      e.theta_goal_rad = m.setpoint_stiffness.theta_goal_rad;
      e.stiffness_Nm_per_rad = m.setpoint_stiffness.stiffness_Nm_per_rad;
    }
    if (m.kind == proto::MessageKind::kSetpoint) {
      e.theta_goal_rad = m.setpoint.theta_goal_rad;
      e.stiffness_pressure_kPa = m.setpoint.stiffness_pressure_kPa;
    } else if (m.kind == proto::MessageKind::kDirectPressure) {
      e.p_d0_kPa = m.direct_pressure.pressure_d0_kPa;
      e.p_d1_kPa = m.direct_pressure.pressure_d1_kPa;
    }
  }
  *scenario = q;
  return true;
}

}  // namespace softjoint::nodes
