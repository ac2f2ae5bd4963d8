#include "valve_dac.hpp"

#include "board.hpp"
#include "gpio.hpp"
#include "pins.hpp"
#include "rcc.hpp"

namespace softjoint::board {
namespace {

constexpr uint32_t kDac = 0x40007400U;
constexpr uint32_t kCr = 0x00U;
constexpr uint32_t kDhr12r1 = 0x08U;
constexpr uint32_t kDhr12r2 = 0x14U;
constexpr uint32_t kCrEn1 = 1U << 0;
constexpr uint32_t kCrEn2 = 1U << 16;  // BOFFx = 0: output buffers on (they drive the front end's input)

}  // namespace

ValveDacStatus ValveDac::open(const ValveDacParams& params) {
  const ValveDacStatus status = validate(params);
  if (status != ValveDacStatus::kOk) return status;
  params_ = params;
  gpio::write(pins::kValveEnable, false);
  gpio::configure(pins::kValveEnable, gpio::Mode::kOutput);
  // Analog mode first: RM0090 asks for the DAC pins to be analog before the DAC is enabled (no parasitic
  // current through the digital input stage).
  gpio::configure(pins::kDacValve0, gpio::Mode::kAnalog);
  gpio::configure(pins::kDacValve1, gpio::Mode::kAnalog);
  rcc::enable(rcc::apb1enr(), rcc::kDacEn);
  const uint16_t vent = valve_dac_code(params_, -1.0f);
  reg(kDac + kDhr12r1) = vent;
  reg(kDac + kDhr12r2) = vent;
  reg(kDac + kCr) = kCrEn1 | kCrEn2;
  last_code_[0] = last_code_[1] = vent;
  open_ = true;
  gpio::write(pins::kValveEnable, true);
  return ValveDacStatus::kOk;
}

void ValveDac::write(const float command[2]) {
  if (!open_) return;
  last_code_[0] = valve_dac_code(params_, command[0]);
  last_code_[1] = valve_dac_code(params_, command[1]);
  reg(kDac + kDhr12r1) = last_code_[0];
  reg(kDac + kDhr12r2) = last_code_[1];
}

void ValveDac::disable() {
  if (open_) {
    const float vent[2] = {-1.0f, -1.0f};
    write(vent);
  }
  gpio::write(pins::kValveEnable, false);
}

}  // namespace softjoint::board
