// fw_stm32f405_core: the whole core on the real board's image, for its size report and the heap link check.
// The self-check runs with its output discarded (there is no console on the board yet); keeping it in a loop
// keeps every algorithm reachable, so the size report is that of the full core. The stack high-water mark is left
// in a variable for a debugger to read.
#include <cstdint>

#include "../selfcheck/core_selfcheck.hpp"
#include "softjoint_fw/stack_paint.hpp"

namespace {

class DiscardPrinter final : public softjoint::fw::Printer {
 public:
  void write(const char*) override {}
};

}  // namespace

volatile std::uint32_t g_stack_high_water_bytes = 0;

int main() {
  DiscardPrinter out;
  for (;;) {
    softjoint::selfcheck::run_selfcheck(out);
    g_stack_high_water_bytes = softjoint::fw::stack::high_water_bytes();
  }
}
