#pragma once
// The one mapping of the operator's commands onto JointController calls. JointNode (frames off the bus) and the
// in-process closed loop (a scenario's events, sim_host/closed_loop) both go through it, so a command does the
// same whichever way it reaches the controller.

#include <cstdint>

#include "softjoint/joint/joint_controller.hpp"
#include "softjoint/protocol/messages.hpp"

namespace softjoint::joint {

// True when message is an operator command (emergency_stop, arm_request, set_mode, setpoint,
// setpoint_stiffness, direct_pressure, operator_heartbeat): it was applied at now_us and *status holds the
// controller's verdict. False for any other message: nothing happens.
bool apply_operator_command(JointController* controller, const protocol::Message& message, uint64_t now_us,
                            CommandStatus* status);

}  // namespace softjoint::joint
