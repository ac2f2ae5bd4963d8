#pragma once
// ARM semihosting (the "bkpt 0xAB" interface of Cortex-M): console output and exit status through the debugger or,
// here, QEMU run with `-semihosting-config enable=on,target=native`. On a real board without a debugger attached
// the bkpt would lock up the core, so only images meant for QEMU (or a debug probe) call these.

#include <cstdint>

#include "softjoint_fw/printer.hpp"

namespace softjoint::fw::semihosting {

// SYS_WRITE0: a NUL-terminated string to the host's console.
void write0(const char* text);
// SYS_WRITEC: one character.
void writec(char c);
// SYS_EXIT_EXTENDED with ADP_Stopped_ApplicationExit: QEMU exits with `status` as its own exit status.
// (Plain SYS_EXIT on 32-bit ARM can only say 0 or 1.)
[[noreturn]] void exit(int status);

// A Printer on the semihosting console.
class ConsolePrinter final : public Printer {
 public:
  void write(const char* text) override { write0(text); }
};

}  // namespace softjoint::fw::semihosting
