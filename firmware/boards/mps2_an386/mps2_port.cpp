#include "mps2_port.hpp"

#include "softjoint_fw/instruction_counter.hpp"

namespace softjoint::board {

uint32_t Mps2Port::work_counter() { return fw::icount::ticks(); }
uint32_t Mps2Port::work_per_count() { return fw::icount::instructions_per_tick(); }

bool semihosting_command_line(char* buffer, std::size_t capacity) {
  if (capacity == 0) return false;
  // SYS_GET_CMDLINE (0x15): r1 points at {buffer, length}; the host writes the line and its length.
  volatile std::uint32_t block[2] = {reinterpret_cast<std::uint32_t>(buffer), static_cast<std::uint32_t>(capacity)};
  register std::uint32_t r0 asm("r0") = 0x15U;
  register volatile std::uint32_t* r1 asm("r1") = block;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  if (r0 != 0U) {
    buffer[0] = '\0';
    return false;
  }
  const std::uint32_t n = block[1] < capacity ? block[1] : static_cast<std::uint32_t>(capacity - 1);
  buffer[n] = '\0';
  return true;
}

bool has_word(const char* text, const char* word) {
  for (const char* p = text; *p != '\0';) {
    while (*p == ' ') ++p;
    const char* w = word;
    const char* q = p;
    while (*w != '\0' && *q == *w) {
      ++q;
      ++w;
    }
    if (*w == '\0' && (*q == ' ' || *q == '\0')) return true;
    while (*p != ' ' && *p != '\0') ++p;
  }
  return false;
}

}  // namespace softjoint::board
