// fw_fault_check: an undefined instruction. UsageFault is not enabled, so it escalates to HardFault, whose handler
// prints the report and exits with 128 + 3; the test expects exactly that status and the report.
#include "softjoint_fw/semihosting.hpp"

int main() {
  softjoint::fw::semihosting::write0("fault_check: executing udf\n");
  asm volatile("udf #0");
  softjoint::fw::semihosting::write0("fault_check: udf returned\n");
  return 0;
}
