#include "softjoint_fw/semihosting.hpp"

namespace softjoint::fw::semihosting {
namespace {

// Operation numbers and the exit reason from the ARM semihosting specification (v2.0).
constexpr std::uint32_t kSysWriteC = 0x03;
constexpr std::uint32_t kSysWrite0 = 0x04;
constexpr std::uint32_t kSysExitExtended = 0x20;
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;

std::uint32_t call(std::uint32_t operation, const void* argument) {
  register std::uint32_t r0 asm("r0") = operation;
  register const void* r1 asm("r1") = argument;
  // "memory": the host reads the buffer r1 points at, so every store to it must have happened.
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace

void write0(const char* text) { call(kSysWrite0, text); }

void writec(char c) { call(kSysWriteC, &c); }

void exit(int status) {
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(status)};
  call(kSysExitExtended, block);
  for (;;) {
    // Without a semihosting host the call above returns; spin rather than run off the end.
  }
}

}  // namespace softjoint::fw::semihosting
