// softjoint_fw/instruction_counter.hpp on the stm32f405: the DWT cycle counter. On silicon this counts core clock
// cycles (168 MHz), not instructions: the figures include flash wait states and bus stalls, which is what the
// real-time budget is about. One tick = one cycle.

#include "softjoint_fw/instruction_counter.hpp"

#include "board.hpp"

namespace softjoint::fw::icount {

namespace {
constexpr std::uint32_t kDemcr = 0xE000EDFCU;
constexpr std::uint32_t kDemcrTrcena = 1U << 24;
constexpr std::uint32_t kDwtCtrl = 0xE0001000U;
constexpr std::uint32_t kDwtCyccnt = 0xE0001004U;
constexpr std::uint32_t kDwtCtrlCyccntena = 1U;
}  // namespace

void start() {
  using softjoint::board::reg;
  reg(kDemcr) |= kDemcrTrcena;
  if ((reg(kDwtCtrl) & kDwtCtrlCyccntena) == 0U) {
    reg(kDwtCyccnt) = 0U;
    reg(kDwtCtrl) |= kDwtCtrlCyccntena;
  }
}

std::uint32_t ticks() { return softjoint::board::reg(kDwtCyccnt); }

std::uint32_t instructions_per_tick() { return 1U; }

}  // namespace softjoint::fw::icount
