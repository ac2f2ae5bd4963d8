#include "softjoint/hal/linux/socketcan_error.hpp"

#include <linux/can.h>
#include <linux/can/error.h>

namespace softjoint::hal {

SocketCanErrorReport decode_socketcan_error(uint32_t can_id, const uint8_t* data, uint8_t len) {
  SocketCanErrorReport r;
  // The kernel always sends error frames with len = CAN_ERR_DLC (8); anything else is not one of them.
  if (data == nullptr || (can_id & CAN_ERR_FLAG) == 0 || len < CAN_ERR_DLC) return r;
  r.valid = true;
  if (can_id & CAN_ERR_CNT) {
    r.has_counters = true;
    r.tx_error_count = data[6];
    r.rx_error_count = data[7];
  }
  const uint8_t ctrl = (can_id & CAN_ERR_CRTL) ? data[1] : 0;
  r.overflow = (ctrl & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)) != 0;
  // Most severe first: a frame can carry several bits (bus-off usually comes with TX_PASSIVE still set).
  if (can_id & CAN_ERR_BUSOFF) {
    r.has_state = true;
    r.state = CanBusState::kBusOff;
  } else if (can_id & CAN_ERR_RESTARTED) {
    r.has_state = true;
    r.state = CanBusState::kErrorActive;
  } else if (ctrl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) {
    r.has_state = true;
    r.state = CanBusState::kErrorPassive;
  } else if (ctrl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) {
    r.has_state = true;
    r.state = CanBusState::kErrorWarning;
  } else if (ctrl & CAN_ERR_CRTL_ACTIVE) {
    r.has_state = true;
    r.state = CanBusState::kErrorActive;
  }
  return r;
}

void apply_socketcan_error(const SocketCanErrorReport& report, CanBusState* state, CanErrorCounters* counters) {
  if (!report.valid || state == nullptr || counters == nullptr) return;
  ++counters->error_frames;
  if (report.overflow) ++counters->rx_overflows;
  if (report.has_counters) {
    counters->tx_error_count = report.tx_error_count;
    counters->rx_error_count = report.rx_error_count;
  }
  if (report.has_state) {
    if (report.state == CanBusState::kBusOff && *state != CanBusState::kBusOff) ++counters->bus_off_events;
    *state = report.state;
  }
}

}  // namespace softjoint::hal
