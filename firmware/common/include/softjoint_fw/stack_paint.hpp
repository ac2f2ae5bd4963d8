#pragma once
// Stack high-water mark by painting: at reset the unused stack is filled with a pattern, and the deepest word that
// no longer holds it shows how much stack the program has ever used. The board's linker script defines the stack
// region with the symbols __stack_limit (lowest address) and __stack_top (initial SP, one past the highest word).

#include <cstdint>

namespace softjoint::fw::stack {

inline constexpr std::uint32_t kPaintPattern = 0xC0FFEE55U;

// Fills [__stack_limit, current SP) with kPaintPattern. Called by the reset handler before anything else runs;
// safe at any optimization level because nothing below SP is live and the loop makes no calls.
void paint();
// Size of the stack region in bytes.
std::uint32_t size_bytes();
// Bytes between __stack_top and the deepest word that no longer holds the pattern: the most stack ever used.
// (A store of the pattern value itself would go unnoticed; nothing in the project writes it.)
std::uint32_t high_water_bytes();

}  // namespace softjoint::fw::stack
