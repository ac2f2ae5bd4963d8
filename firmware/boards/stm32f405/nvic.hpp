#pragma once
// The few NVIC operations the drivers need (ARMv7-M ARM B3.4). The STM32F4 implements 4 priority bits: the
// priority byte's top nibble, 0 = most urgent.

#include <cstdint>

#include "board.hpp"

namespace softjoint::board::nvic {

// Interrupt numbers (the vector table's order in startup.cpp, RM0090 table 61).
inline constexpr uint32_t kCan1TxIrq = 19;
inline constexpr uint32_t kCan1Rx0Irq = 20;
inline constexpr uint32_t kCan1SceIrq = 22;
inline constexpr uint32_t kTim7Irq = 55;
inline constexpr uint32_t kDma2Stream0Irq = 56;

inline void set_priority(uint32_t irq, uint32_t priority) {
  volatile uint8_t* ipr = reinterpret_cast<volatile uint8_t*>(0xE000E400U);
  ipr[irq] = static_cast<uint8_t>((priority & 0xFU) << 4);
}

inline void enable(uint32_t irq) { reg(0xE000E100U + 4U * (irq / 32U)) = 1U << (irq % 32U); }
inline void disable(uint32_t irq) { reg(0xE000E180U + 4U * (irq / 32U)) = 1U << (irq % 32U); }

// PRIMASK save/restore around short critical sections.
inline uint32_t save_and_disable_interrupts() {
  uint32_t primask = 0;
  asm volatile("mrs %0, primask\n cpsid i" : "=r"(primask)::"memory");
  return primask;
}
inline void restore_interrupts(uint32_t primask) { asm volatile("msr primask, %0" ::"r"(primask) : "memory"); }

}  // namespace softjoint::board::nvic
