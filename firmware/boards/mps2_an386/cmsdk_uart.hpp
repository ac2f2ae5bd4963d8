#pragma once
// Polled CMSDK APB UART: non-blocking byte in and out. The SLCAN link polls it from the main loop.

#include "board.hpp"

namespace softjoint::board {

class UartDriver {
 public:
  explicit UartDriver(CmsdkUart& uart) : uart_(uart) {}
  // TX and RX on. The divider only matters on hardware (QEMU ignores the rate; it needs >= 16).
  void init(std::uint32_t baud) {
    std::uint32_t div = kSystemClockHz / baud;
    if (div < 16U) div = 16U;
    uart_.bauddiv = div;
    uart_.ctrl = 0x3U;
  }
  bool read(char* c) {
    if ((uart_.state & 0x2U) == 0U) return false;
    *c = static_cast<char>(uart_.data & 0xFFU);
    return true;
  }
  bool write(char c) {
    if ((uart_.state & 0x1U) != 0U) return false;
    uart_.data = static_cast<std::uint8_t>(c);
    return true;
  }

 private:
  CmsdkUart& uart_;
};

}  // namespace softjoint::board
