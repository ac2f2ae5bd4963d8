#include "softjoint/joint/operator_command.hpp"

namespace softjoint::joint {

namespace proto = protocol;

bool apply_operator_command(JointController* c, const proto::Message& m, uint64_t now_us, CommandStatus* status) {
  switch (m.kind) {
    case proto::MessageKind::kEmergencyStop:
      c->emergency_stop();
      *status = CommandStatus::kAccepted;
      return true;
    case proto::MessageKind::kArmRequest:
      switch (m.arm_request.action) {
        case proto::ArmAction::kArm: *status = c->arm(now_us); return true;
        case proto::ArmAction::kDisarm: *status = c->disarm(now_us); return true;
        case proto::ArmAction::kClearFaults: *status = c->reset_faults(now_us); return true;
      }
      *status = CommandStatus::kRefusedOutOfRange;  // not a decoded value: decode checks it
      return true;
    case proto::MessageKind::kSetMode:
      // Both ControlMode enums carry the same numbers (PROTOCOL.md); the state machine checks the value.
      *status = c->set_mode(static_cast<uint8_t>(m.set_mode.mode), now_us);
      return true;
    case proto::MessageKind::kSetpoint:
      *status = c->set_setpoint(m.setpoint.theta_goal_rad, m.setpoint.stiffness_pressure_kPa, now_us);
      return true;
    case proto::MessageKind::kSetpointStiffness:
      *status = c->set_setpoint_stiffness(m.setpoint_stiffness.theta_goal_rad,
                                          m.setpoint_stiffness.stiffness_Nm_per_rad, now_us);
      return true;
    case proto::MessageKind::kDirectPressure:
      *status = c->set_direct_pressures(m.direct_pressure.pressure_d0_kPa, m.direct_pressure.pressure_d1_kPa, now_us);
      return true;
    case proto::MessageKind::kOperatorHeartbeat:
      c->operator_alive(now_us);
      *status = CommandStatus::kAccepted;
      return true;
    default:
      return false;
  }
}

}  // namespace softjoint::joint
