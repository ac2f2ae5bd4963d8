// fw_icount_check: verifies the instruction counter (softjoint_fw/instruction_counter.hpp) against hand-written
// loops whose instruction counts are known exactly: 2 instructions per iteration (subs, bne) and 3 (with a nop).
// For each loop the count must grow by exactly 2 (3) per iteration, within the counter's resolution, and the fixed
// part (call, return, counter reads) must be small and non-negative. Prints every measurement; exits 0 only if all
// hold. Run under -icount shift=0 (that is what makes a tick a fixed number of instructions).

#include <cstdint>

#include "softjoint_fw/instruction_counter.hpp"
#include "softjoint_fw/semihosting.hpp"

namespace {

using softjoint::fw::icount::count;

__attribute__((noinline)) void loop2(std::uint32_t n) {
  asm volatile(
      "1: subs %0, %0, #1\n"
      "   bne 1b\n"
      : "+r"(n)::"cc");
}

__attribute__((noinline)) void loop3(std::uint32_t n) {
  asm volatile(
      "1: subs %0, %0, #1\n"
      "   nop\n"
      "   bne 1b\n"
      : "+r"(n)::"cc");
}

// Checks one loop: counts at several lengths, their differences against the known per-iteration cost.
template <typename Loop>
bool check_loop(softjoint::fw::Printer& out, const char* name, Loop loop, std::int64_t per_iteration) {
  const std::int64_t resolution = softjoint::fw::icount::instructions_per_tick();
  const std::uint32_t lengths[] = {1, 1000, 12345, 100000};
  std::int64_t measured[4] = {};
  bool ok = true;
  for (int i = 0; i < 4; ++i) {
    const std::uint32_t n = lengths[i];
    measured[i] = static_cast<std::int64_t>(count([&] { loop(n); }));
    const std::int64_t fixed = measured[i] - per_iteration * n;
    out.write(name);
    out.value(" n", n);
    out.value("  instructions", measured[i]);
    out.value("  fixed_part", fixed);
    // Quantization: a measured count is the true one rounded to a tick in either direction.
    if (fixed < -resolution || fixed > 64 + resolution) ok = false;
    if (i > 0) {
      const std::int64_t expected = per_iteration * (n - lengths[0]);
      const std::int64_t error = (measured[i] - measured[0]) - expected;
      out.value("  slope_error", error);
      if (error <= -2 * resolution || error >= 2 * resolution) ok = false;
    }
  }
  return ok;
}

}  // namespace

int main() {
  softjoint::fw::semihosting::ConsolePrinter out;
  softjoint::fw::icount::start();
  out.value("icount.instructions_per_tick", softjoint::fw::icount::instructions_per_tick());
  const std::uint64_t empty = count([] {});
  out.value("icount.empty_region", empty);
  const bool ok2 = check_loop(out, "loop2", loop2, 2);
  const bool ok3 = check_loop(out, "loop3", loop3, 3);
  out.line(ok2 && ok3 ? "icount_check PASS" : "icount_check FAIL");
  return ok2 && ok3 ? 0 : 1;
}
