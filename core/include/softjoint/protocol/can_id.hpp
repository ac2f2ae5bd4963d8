#pragma once
// CAN id layout: id = node << 5 | command (ODrive style), 11-bit standard ids. 0x000 and 0x700 and up are reserved
// (CANopen NMT and heartbeat ranges) and are never produced or accepted; that is why node ids stop at 55
// (56 << 5 == 0x700).

#include <cstdint>

#include "softjoint/protocol/protocol_constants.hpp"

namespace softjoint::protocol {

// Pass as expected_node to decode to accept a frame from any valid node.
inline constexpr uint8_t kAnyNode = 0;

constexpr bool is_valid_node(uint8_t node) { return node >= kNodeMin && node <= kNodeMax; }

// Only meaningful for a valid node and a command below 1 << kCommandBits.
constexpr uint32_t make_id(uint8_t node, uint8_t command) {
  return (static_cast<uint32_t>(node) << kCommandBits) | (command & ((1u << kCommandBits) - 1u));
}

constexpr uint8_t node_of(uint32_t id) {
  return static_cast<uint8_t>((id >> kCommandBits) & ((1u << kNodeBits) - 1u));
}

constexpr uint8_t command_of(uint32_t id) { return static_cast<uint8_t>(id & ((1u << kCommandBits) - 1u)); }

// Reserved ids, and anything that is not an 11-bit standard id.
constexpr bool is_reserved_id(uint32_t id) { return id < kReservedIdBelow || id >= kReservedIdFrom; }

}  // namespace softjoint::protocol
