#pragma once
// One SLCAN link carries both buses of the simulated board (firmware/boards/mps2_an386/slcan_link.hpp, the plant
// node's sim_host/nodes/slcan_link.hpp): a frame belongs to the plant I/O bus when its command is one of the
// plant I/O messages, to the system bus otherwise. The command field alone decides (id = node << 5 | command),
// so a frame for another node is routed like one for this node, as a real bus would carry it.

#include <cstdint>

#include "softjoint/protocol/messages.hpp"

namespace softjoint::protocol::slcan {

constexpr bool is_plant_io_frame(uint32_t id) {
  const uint32_t c = id & ((1u << kCommandBits) - 1u);
  return c == ValveCommand::kCommand || c == PressureSample::kCommand || c == ImuAccel::kCommand ||
         c == ImuGyro::kCommand || c == LockstepTick::kCommand;
}

constexpr bool is_lockstep_tick_frame(uint32_t id) {
  return (id & ((1u << kCommandBits) - 1u)) == LockstepTick::kCommand;
}

}  // namespace softjoint::protocol::slcan
