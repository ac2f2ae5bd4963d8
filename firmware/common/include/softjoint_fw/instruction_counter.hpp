#pragma once
// Counting the instructions a code region executes, for the firmware benchmarks (MPC solve, inner tick).
//
// Under `qemu-system-arm -icount shift=0` every guest instruction advances QEMU's virtual clock by exactly 1 ns,
// and the peripherals' timers run from that clock. On mps2_an386 the counter is the CMSDK APB timer 1 (free
// running at the board's 25 MHz PCLK), so one tick = 40 ns = 40 instructions: counts are exact up to a resolution
// of 40 instructions, and a region costs ~8 instructions of counter reads on top of its own (see
// tests/firmware/images/icount_check.cpp, which verifies both against loops of known length).
// On real silicon the same ticks measure time, not instructions (flash wait states, bus stalls).
//
// Usage:
//   softjoint::fw::icount::start();                       // once, at startup
//   const auto n = softjoint::fw::icount::count([&] { solver.solve(problem); });
//   printer.value("mpc_instructions", n);
// or around a region that is not a lambda:
//   const auto t0 = softjoint::fw::icount::ticks();  ...  const auto n = softjoint::fw::icount::since(t0);

#include <cstdint>

namespace softjoint::fw::icount {

// Starts the free-running counter. Idempotent. The board's implementation owns its timer (mps2: APB timer 1).
void start();
// Raw counter value; increases by one every instructions_per_tick() instructions and wraps at 2^32 ticks
// (2^32 * 40 instructions, about 172 s of emulated time on mps2).
std::uint32_t ticks();
// Instructions per tick (40 on mps2_an386 under -icount shift=0).
std::uint32_t instructions_per_tick();

// Instructions since the tick count t0 (one wrap of the counter is handled by the unsigned subtraction).
inline std::uint64_t since(std::uint32_t t0) {
  return static_cast<std::uint64_t>(ticks() - t0) * instructions_per_tick();
}

// Instructions executed by f(), quantized to instructions_per_tick().
template <typename F>
std::uint64_t count(F&& f) {
  const std::uint32_t t0 = ticks();
  f();
  return since(t0);
}

}  // namespace softjoint::fw::icount
