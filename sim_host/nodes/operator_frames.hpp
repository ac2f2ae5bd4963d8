#pragma once
// Operator events (closed_loop::OperatorEvent) as the system-bus frames an operator sends, and the scenario as
// the controller receives it over the bus: the setpoint signals are scaled integers (theta 1e-4 rad, pressures
// 0.01 kPa), so a goal of -60 deg arrives as -1.0472 rad. quantize_for_bus() applies exactly that rounding (an
// encode/decode round trip through the codec) so that an in-process run of the quantized scenario is the
// reference a lockstep bus run must match bit for bit.

#include <cstdint>

#include "scenario.hpp"
#include "softjoint/protocol/can_frame.hpp"

namespace softjoint::nodes {

// False when the codec refuses a value (NaN, out of the signal's range).
bool operator_event_frame(const closed_loop::OperatorEvent& event, uint8_t node, protocol::CanFrame* frame);

// The operator action a received command frame stands for; false for anything that is not one.
bool operator_action_of(const protocol::CanFrame& frame, closed_loop::OperatorAction* action);

// Replaces each operator event's values by what the controller decodes from its frame. False (scenario
// unchanged) if any event cannot be encoded.
bool quantize_for_bus(closed_loop::Scenario* scenario, uint8_t node);

}  // namespace softjoint::nodes
