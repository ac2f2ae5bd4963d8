// fw_selfcheck: the self-check on the Cortex-M4F, printed over semihosting, followed by the stack high-water mark.
#include "core_selfcheck.hpp"
#include "softjoint_fw/semihosting.hpp"
#include "softjoint_fw/stack_paint.hpp"

int main() {
  softjoint::fw::semihosting::ConsolePrinter out;
  softjoint::selfcheck::run_selfcheck(out);
  // Not compared with the host (no such number there): read by the size figures in the report.
  out.value("stack.high_water_bytes", softjoint::fw::stack::high_water_bytes());
  out.value("stack.size_bytes", softjoint::fw::stack::size_bytes());
  return 0;
}
