#pragma once
// Peripheral clock enables (RM0090 6.3.10-6.3.14) and the reset-cause flags (RCC_CSR, 6.3.21).

#include <cstdint>

#include "board.hpp"

namespace softjoint::board::rcc {

inline constexpr uint32_t kBase = 0x40023800U;
inline volatile uint32_t& ahb1enr() { return reg(kBase + 0x30U); }
inline volatile uint32_t& apb1enr() { return reg(kBase + 0x40U); }
inline volatile uint32_t& apb2enr() { return reg(kBase + 0x44U); }
inline volatile uint32_t& csr() { return reg(kBase + 0x74U); }

// AHB1ENR
inline constexpr uint32_t kGpioAEn = 1U << 0;
inline constexpr uint32_t kGpioBEn = 1U << 1;
inline constexpr uint32_t kGpioCEn = 1U << 2;
inline constexpr uint32_t kDma2En = 1U << 22;
// APB1ENR
inline constexpr uint32_t kTim2En = 1U << 0;
inline constexpr uint32_t kTim5En = 1U << 3;
inline constexpr uint32_t kTim7En = 1U << 5;
inline constexpr uint32_t kCan1En = 1U << 25;
inline constexpr uint32_t kDacEn = 1U << 29;
// APB2ENR
inline constexpr uint32_t kAdc1En = 1U << 8;
inline constexpr uint32_t kSpi1En = 1U << 12;
// CSR
inline constexpr uint32_t kCsrRemoveFlags = 1U << 24;  // RMVF
inline constexpr uint32_t kCsrIwdgReset = 1U << 29;    // IWDGRSTF

// Sets the enable bits and reads the register back: the clock is running before the peripheral is touched
// (the STM32F40x errata sheet ES0182 asks for a short delay after enabling a peripheral clock).
inline void enable(volatile uint32_t& enr, uint32_t bits) {
  enr = enr | bits;
  const uint32_t readback = enr;
  (void)readback;
}

}  // namespace softjoint::board::rcc
