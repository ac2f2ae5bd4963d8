#pragma once
// Decoding SocketCAN error frames (linux/can/error.h) into the bus state and counters of can_bus.hpp.
// Pure functions on the frame's bytes, so they are unit-tested with synthetic frames on kernels without CAN.

#include <cstdint>

#include "softjoint/hal/can_bus.hpp"

namespace softjoint::hal {

// What one error frame says. The controller's state is reported only when the frame carries it.
struct SocketCanErrorReport {
  bool valid = false;            // false: not an error frame (CAN_ERR_FLAG clear) or shorter than 8 bytes
  bool has_state = false;        // the frame reports a (new) fault confinement state
  CanBusState state = CanBusState::kErrorActive;
  bool has_counters = false;     // CAN_ERR_CNT: data[6] = TEC, data[7] = REC
  uint8_t tx_error_count = 0;
  uint8_t rx_error_count = 0;
  bool overflow = false;         // the controller lost frames (CAN_ERR_CRTL_RX/TX_OVERFLOW)
};

// can_id with the kernel's flag bits (CAN_ERR_FLAG etc.), the payload and its length as received.
SocketCanErrorReport decode_socketcan_error(uint32_t can_id, const uint8_t* data, uint8_t len);

// Folds a report into the tracked state: counts the error frame, a transition into bus-off, an overflow, and
// takes the new state and counters when the report has them. Invalid reports change nothing.
void apply_socketcan_error(const SocketCanErrorReport& report, CanBusState* state, CanErrorCounters* counters);

}  // namespace softjoint::hal
