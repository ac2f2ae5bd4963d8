#pragma once
// The CMSDK APB watchdog of AN386 (ARM DDI0479C 4.6; QEMU: hw/watchdog/cmsdk-apb-watchdog.c, mapped at 0x40008000,
// clocked at kSystemClockHz, its interrupt wired to the NMI). It counts WDOGLOAD down; the first time it reaches 0
// it raises its interrupt and reloads, the second time (the interrupt still not cleared) it resets the board.
// A kick clears the interrupt (WDOGINTCLR), which also reloads the counter. So WDOGLOAD is half the timeout: the
// board resets `timeout_us` after the last kick, and the NMI half-way there records why (note_expiry).
//
// The cause survives the reset in a record at the end of RAM that no section covers (mps2_an386.ld,
// __reset_record): QEMU's reset reloads every ELF segment and zeroes their .bss part, the rest of RAM stays.

#include <cstdint>

#include "board.hpp"
#include "softjoint/protocol/messages.hpp"

namespace softjoint::board::watchdog {

// WDOGLOAD for a reset timeout_us after the last kick (two expiries of the counter).
constexpr std::uint32_t load_for(std::uint32_t timeout_us) {
  return static_cast<std::uint32_t>(static_cast<std::uint64_t>(timeout_us) * (kSystemClockHz / 1'000'000U) / 2U);
}
static_assert(load_for(50'000) == 625'000, "50 ms at 25 MHz: 1.25 M counts, in two expiries");

// Loads the counter, enables the interrupt (NMI) and the reset, locks the registers.
void start(std::uint32_t timeout_us);
bool started();
// Clears the interrupt and reloads the counter (does nothing before start()).
void kick();

// From the NMI: if the watchdog raised it, the inner tick has stopped kicking; records the cause for the next boot
// and returns true (the reset follows at the second expiry).
bool note_expiry();

// At boot: why this start (kWatchdog when note_expiry() ran before the reset, else kPowerOn), and forgets it.
protocol::ResetCause take_reset_cause();

}  // namespace softjoint::board::watchdog
