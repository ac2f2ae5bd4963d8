#pragma once
// A classic CAN frame as the core's codec reads and writes it. The HAL's buses carry this type, so the core never
// includes a platform header (SocketCAN's struct can_frame, a bxCAN mailbox).

#include <cstdint>

namespace softjoint::protocol {

inline constexpr int kMaxClassicCanPayload = 8;

struct CanFrame {
  uint32_t id = 0;      // 11-bit standard identifier (0x000-0x7FF)
  uint8_t dlc = 0;      // payload length in bytes, 0-8
  uint8_t data[kMaxClassicCanPayload] = {};
};

}  // namespace softjoint::protocol
