// fw_stm32f405_selfcheck: the self-check on the stm32f405 image, printed over semihosting, for QEMU's
// netduinoplus2 machine (an STM32F405RG). It proves the board's start-up, memory map (CCM stack) and clock code
// (QEMU does not model the RCC, so this also exercises the bounded fall-back to HSI) on the real board's layout.
// Never flashed: a bkpt without a debugger would halt the real chip.
#include "../selfcheck/core_selfcheck.hpp"
#include "board.hpp"
#include "softjoint_fw/semihosting.hpp"
#include "softjoint_fw/stack_paint.hpp"

int main() {
  softjoint::fw::semihosting::ConsolePrinter out;
  softjoint::selfcheck::run_selfcheck(out);
  out.value("board.clock_status", static_cast<std::uint32_t>(softjoint::board::clock_status()));
  out.value("stack.high_water_bytes", softjoint::fw::stack::high_water_bytes());
  out.value("stack.size_bytes", softjoint::fw::stack::size_bytes());
  softjoint::fw::semihosting::exit(0);
}
