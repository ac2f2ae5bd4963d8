#include "softjoint_fw/cortex_m_runtime.hpp"

#include <cstdint>

#include "softjoint_fw/stack_paint.hpp"

extern "C" {
// From softjoint_cortex_m_sections.ld.
extern std::uint32_t __data_load;
extern std::uint32_t __data_start;
extern std::uint32_t __data_end;
extern std::uint32_t __bss_start;
extern std::uint32_t __bss_end;
using Constructor = void (*)();
extern Constructor __init_array_start[];
extern Constructor __init_array_end[];
}

namespace softjoint::fw::runtime {

void start() {
  stack::paint();
  // volatile: otherwise GCC recognizes the loops and calls memcpy/memset, which is fine today but would make the
  // start-up depend on library code running before .data exists.
  const volatile std::uint32_t* src = &__data_load;
  for (volatile std::uint32_t* dst = &__data_start; dst < &__data_end;) *dst++ = *src++;
  for (volatile std::uint32_t* dst = &__bss_start; dst < &__bss_end;) *dst++ = 0U;
  for (Constructor* c = __init_array_start; c < __init_array_end; ++c) (*c)();
}

}  // namespace softjoint::fw::runtime
