#pragma once
// The C/C++ run-time start-up every Cortex-M board's reset handler calls (after enabling the FPU).

namespace softjoint::fw::runtime {

// Paints the stack (stack_paint.hpp), copies .data from flash, zeroes .bss and runs the static constructors
// (.init_array, by hand: -nostartfiles leaves out crt0 and _init, so __libc_init_array is not used).
void start();

}  // namespace softjoint::fw::runtime
