#include "softjoint/joint/joint_state_machine.hpp"

namespace softjoint::joint {

const char* to_string(JointState state) {
  switch (state) {
    case JointState::kBoot: return "boot";
    case JointState::kIdle: return "idle";
    case JointState::kArmed: return "armed";
    case JointState::kClosedLoop: return "closed_loop";
    case JointState::kFault: return "fault";
  }
  return "unknown";
}

const char* to_string(ControlMode mode) {
  switch (mode) {
    case ControlMode::kVent: return "vent";
    case ControlMode::kHoldPressures: return "hold_pressures";
    case ControlMode::kPositionStiffnessMpc: return "mpc4";
    case ControlMode::kBaselineMpc: return "mpc2";
    case ControlMode::kDirectPressure: return "direct_pressure";
  }
  return "unknown";
}

const char* to_string(CommandStatus status) {
  switch (status) {
    case CommandStatus::kAccepted: return "accepted";
    case CommandStatus::kRefusedFaultLatched: return "refused: a fault is latched, reset first";
    case CommandStatus::kRefusedNotArmed: return "refused: the joint is not armed";
    case CommandStatus::kRefusedBooting: return "refused: the joint is still booting";
    case CommandStatus::kRefusedInvalidMode: return "refused: unknown mode";
    case CommandStatus::kRefusedFaultStillActive: return "refused: the fault condition is still present";
    case CommandStatus::kRefusedArmed: return "refused: disarm first";
    case CommandStatus::kRefusedOutOfRange: return "refused: value out of range";
  }
  return "unknown";
}

void JointStateMachine::finish_boot(bool parameters_valid) {
  if (state_ != JointState::kBoot) return;
  if (parameters_valid) {
    state_ = JointState::kIdle;
  } else {
    latch_faults(kFaultInvalidParameters);
  }
}

CommandStatus JointStateMachine::arm() {
  if (state_ == JointState::kBoot) return CommandStatus::kRefusedBooting;
  if (state_ == JointState::kFault) return CommandStatus::kRefusedFaultLatched;
  if (state_ == JointState::kIdle) {
    state_ = JointState::kArmed;
    mode_ = ControlMode::kVent;
  }
  return CommandStatus::kAccepted;
}

CommandStatus JointStateMachine::disarm() {
  if (state_ == JointState::kBoot) return CommandStatus::kRefusedBooting;
  if (armed()) state_ = JointState::kIdle;
  // Disarming a faulted joint is harmless and keeps the fault latched.
  mode_ = ControlMode::kVent;
  return CommandStatus::kAccepted;
}

CommandStatus JointStateMachine::set_mode(uint8_t mode) {
  if (mode >= kControlModeCount) return CommandStatus::kRefusedInvalidMode;
  if (state_ == JointState::kBoot) return CommandStatus::kRefusedBooting;
  if (state_ == JointState::kFault) return CommandStatus::kRefusedFaultLatched;
  if (!armed()) return CommandStatus::kRefusedNotArmed;
  mode_ = static_cast<ControlMode>(mode);
  state_ = mode_ == ControlMode::kVent ? JointState::kArmed : JointState::kClosedLoop;
  return CommandStatus::kAccepted;
}

void JointStateMachine::emergency_stop() { latch_faults(kFaultEmergencyStop); }

void JointStateMachine::latch_faults(uint16_t faults) {
  if (faults == 0) return;
  latched_faults_ = static_cast<uint16_t>(latched_faults_ | faults);
  state_ = JointState::kFault;
}

CommandStatus JointStateMachine::reset_faults(uint16_t still_active_faults) {
  if (state_ != JointState::kFault) return CommandStatus::kAccepted;
  // Invalid parameters are fixed by writing parameters, which the caller reports as still active until then.
  if (still_active_faults != 0) return CommandStatus::kRefusedFaultStillActive;
  latched_faults_ = 0;
  state_ = JointState::kIdle;
  mode_ = ControlMode::kVent;
  return CommandStatus::kAccepted;
}

SafeAction JointStateMachine::safe_action() const {
  switch (state_) {
    case JointState::kClosedLoop:
      return SafeAction::kNone;
    case JointState::kFault:
      // A solver in trouble leaves the plant healthy: hold the last safe pressures rather than collapse.
      return latched_faults_ == kFaultMpcTrouble ? SafeAction::kHoldPressures : SafeAction::kVent;
    case JointState::kBoot:
    case JointState::kIdle:
    case JointState::kArmed:
      break;
  }
  return SafeAction::kVent;
}

}  // namespace softjoint::joint
