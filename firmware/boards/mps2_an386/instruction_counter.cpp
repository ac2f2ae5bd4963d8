// softjoint_fw/instruction_counter.hpp on mps2_an386: CMSDK APB timer 1, free running from PCLK = 25 MHz.
// Under -icount shift=0 QEMU's virtual clock advances 1 ns per instruction, so one timer tick is 40 instructions.

#include "softjoint_fw/instruction_counter.hpp"

#include "board.hpp"

namespace softjoint::fw::icount {

namespace {
constexpr std::uint32_t kNanosecondsPerInstruction = 1;  // -icount shift=0: 2^0 ns
constexpr std::uint32_t kInstructionsPerTick = 1'000'000'000U / softjoint::board::kSystemClockHz / kNanosecondsPerInstruction;
static_assert(1'000'000'000U % softjoint::board::kSystemClockHz == 0, "a tick must be a whole number of ns");
}  // namespace

void start() {
  auto& timer = softjoint::board::timer1();
  if ((timer.ctrl & 1U) != 0U) return;
  timer.reload = 0xFFFFFFFFU;
  timer.value = 0xFFFFFFFFU;
  timer.ctrl = 1U;  // enable, no interrupt, internal clock
}

// The timer counts down; invert it so that the counter increases.
std::uint32_t ticks() { return ~softjoint::board::timer1().value; }

std::uint32_t instructions_per_tick() { return kInstructionsPerTick; }

}  // namespace softjoint::fw::icount
