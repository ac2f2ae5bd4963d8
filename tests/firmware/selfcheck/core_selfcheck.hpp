#pragma once
// The fixed-memory self-check: every core algorithm once, on fixed inputs, with its results printed.
// The same source runs on the host (tests/firmware, softjoint_selfcheck_host) and on the Cortex-M4F
// (image fw_selfcheck); tests/firmware/compare_selfcheck.py checks that both print the same numbers.

#include "softjoint_fw/printer.hpp"

namespace softjoint::selfcheck {

void run_selfcheck(softjoint::fw::Printer& out);

}  // namespace softjoint::selfcheck
