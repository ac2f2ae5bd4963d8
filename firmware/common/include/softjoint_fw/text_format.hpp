#pragma once
// Allocation-free number formatting for the firmware (newlib's printf family pulls in malloc and ~20 KiB).
//
// Plain C++ with no platform headers, so the host builds the very same code: the fixed-memory self-check compares
// the firmware's printed numbers with the host's, and both must go through one formatter for that to mean anything.
// Every function writes a NUL-terminated string into `out` (capacity `size` bytes including the NUL), returns the
// number of characters written without the NUL, and truncates rather than overflows.

#include <cstddef>
#include <cstdint>

namespace softjoint::fw {

// Enough for any value these functions produce ("-1.23456789012345678e-308" plus the NUL).
inline constexpr std::size_t kNumberBufferSize = 32;

std::size_t format_uint(char* out, std::size_t size, std::uint64_t value);
std::size_t format_int(char* out, std::size_t size, std::int64_t value);
// "0x" followed by exactly 8 lowercase hex digits.
std::size_t format_hex32(char* out, std::size_t size, std::uint32_t value);
// Scientific notation with `significant_digits` (1..17) digits: "-1.23456789e-05", "0.00000000e+00", "nan", "inf".
// Correctly rounded to within a few units of 1e-15 relative (the scaling by ten is done in double); ample for the
// 9 digits that round-trip a float.
std::size_t format_scientific(char* out, std::size_t size, double value, int significant_digits = 9);

}  // namespace softjoint::fw
