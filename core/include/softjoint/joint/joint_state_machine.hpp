#pragma once
// The joint's state machine: boot -> idle <-> armed <-> closed loop, and fault from anywhere.
// It decides what is allowed and what the valves do when no mode runs; it holds no timers (the supervisor
// detects faults from time arguments and reports them here).

#include <cstdint>

#include "softjoint/joint/joint_state.hpp"

namespace softjoint::joint {

enum class CommandStatus : uint8_t {
  kAccepted = 0,
  kRefusedFaultLatched = 1,     // a fault is latched: reset first
  kRefusedNotArmed = 2,         // a closed-loop mode needs the joint armed
  kRefusedBooting = 3,          // the joint has not finished booting
  kRefusedInvalidMode = 4,      // the mode number is not a ControlMode
  kRefusedFaultStillActive = 5, // reset refused: the fault condition is still present
  kRefusedArmed = 6,            // parameters change only when disarmed
  kRefusedOutOfRange = 7,       // a value outside its limits
};

const char* to_string(CommandStatus status);

class JointStateMachine {
 public:
  // Leaves kBoot: to kIdle with valid parameters, else to kFault with kFaultInvalidParameters.
  void finish_boot(bool parameters_valid);

  CommandStatus arm();
  CommandStatus disarm();
  // Any mode number from the bus is checked here; kVent while armed returns to kArmed.
  CommandStatus set_mode(uint8_t mode);
  // Latches kFaultEmergencyStop; the valves vent at once.
  void emergency_stop();
  // Latches the given fault bits; any nonzero set moves the joint to kFault.
  void latch_faults(uint16_t faults);
  // Clears the latched faults and returns to kIdle, refused while any of them is still active.
  CommandStatus reset_faults(uint16_t still_active_faults);

  JointState state() const { return state_; }
  ControlMode mode() const { return mode_; }
  uint16_t latched_faults() const { return latched_faults_; }
  bool armed() const { return state_ == JointState::kArmed || state_ == JointState::kClosedLoop; }
  bool parameters_writable() const { return !armed(); }
  // What the valves do this tick; kNone only while a closed-loop mode runs.
  SafeAction safe_action() const;

 private:
  JointState state_ = JointState::kBoot;
  ControlMode mode_ = ControlMode::kVent;
  uint16_t latched_faults_ = 0;
};

}  // namespace softjoint::joint
