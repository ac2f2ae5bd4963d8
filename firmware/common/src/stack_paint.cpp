#include "softjoint_fw/stack_paint.hpp"

extern "C" {
// From the board's linker script.
extern std::uint32_t __stack_limit;
extern std::uint32_t __stack_top;
}

namespace softjoint::fw::stack {

void paint() {
  std::uint32_t* sp = nullptr;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (volatile std::uint32_t* p = &__stack_limit; p < sp; ++p) *p = kPaintPattern;
}

std::uint32_t size_bytes() {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&__stack_top) -
                                    reinterpret_cast<std::uintptr_t>(&__stack_limit));
}

std::uint32_t high_water_bytes() {
  const volatile std::uint32_t* p = &__stack_limit;
  while (p < &__stack_top && *p == kPaintPattern) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&__stack_top) -
                                    reinterpret_cast<std::uintptr_t>(p));
}

}  // namespace softjoint::fw::stack
