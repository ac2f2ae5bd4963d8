#include "gpio.hpp"

#include "board.hpp"
#include "rcc.hpp"

namespace softjoint::board::gpio {
namespace {

constexpr uint32_t kGpioBase = 0x40020000U;
constexpr uint32_t kPortStride = 0x400U;
constexpr uint32_t kModer = 0x00U;
constexpr uint32_t kOtyper = 0x04U;
constexpr uint32_t kOspeedr = 0x08U;
constexpr uint32_t kPupdr = 0x0CU;
constexpr uint32_t kIdr = 0x10U;
constexpr uint32_t kBsrr = 0x18U;
constexpr uint32_t kAfrl = 0x20U;

uint32_t port_base(const pins::Pin& pin) { return kGpioBase + kPortStride * static_cast<uint32_t>(pin.port); }

void set_field(uint32_t address, uint32_t shift, uint32_t width_mask, uint32_t value) {
  reg(address) = (reg(address) & ~(width_mask << shift)) | ((value & width_mask) << shift);
}

}  // namespace

void configure(const pins::Pin& pin, Mode mode, Pull pull) {
  rcc::enable(rcc::ahb1enr(), 1U << static_cast<uint32_t>(pin.port));
  const uint32_t base = port_base(pin);
  const uint32_t n = pin.number;
  if (mode == Mode::kAlternate) {
    // AF first: the pin switches to the peripheral only when MODER says so.
    set_field(base + kAfrl + 4U * (n / 8U), 4U * (n % 8U), 0xFU, pin.af);
  }
  set_field(base + kOtyper, n, 0x1U, 0U);
  set_field(base + kOspeedr, 2U * n, 0x3U, mode == Mode::kAlternate ? 2U : 0U);
  set_field(base + kPupdr, 2U * n, 0x3U, static_cast<uint32_t>(pull));
  set_field(base + kModer, 2U * n, 0x3U, static_cast<uint32_t>(mode));
}

void write(const pins::Pin& pin, bool high) {
  reg(port_base(pin) + kBsrr) = high ? (1U << pin.number) : (1U << (pin.number + 16U));
}

bool read(const pins::Pin& pin) { return ((reg(port_base(pin) + kIdr) >> pin.number) & 1U) != 0U; }

}  // namespace softjoint::board::gpio
