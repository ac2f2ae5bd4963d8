#pragma once
// stm32f405 (STM32F405RG/VG class, Cortex-M4F at 168 MHz): clock constants and the few core registers the start-up
// uses. Peripheral drivers (bxCAN, DAC, ADC+DMA, SPI IMU, IWDG, flash parameters) come with issue 6 and keep
// their registers in their own headers; the pin map will live in pins.hpp.

#include <cstdint>

namespace softjoint::board {

// The crystal on the valve controller board. The PLL settings in clock.cpp assume 8 MHz (PLLM = 8 -> 1 MHz).
inline constexpr std::uint32_t kHseHz = 8'000'000;
inline constexpr std::uint32_t kHsiHz = 16'000'000;
inline constexpr std::uint32_t kSystemClockHz = 168'000'000;  // SYSCLK = HCLK
inline constexpr std::uint32_t kApb1ClockHz = 42'000'000;     // PCLK1 = HCLK / 4 (max 42 MHz); APB1 timers 84 MHz
inline constexpr std::uint32_t kApb2ClockHz = 84'000'000;     // PCLK2 = HCLK / 2 (max 84 MHz); APB2 timers 168 MHz

inline volatile std::uint32_t& reg(std::uint32_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}

inline volatile std::uint32_t& scb_cpacr() { return reg(0xE000ED88U); }
inline volatile std::uint32_t& scb_aircr() { return reg(0xE000ED0CU); }
inline volatile std::uint32_t& scb_cfsr() { return reg(0xE000ED28U); }
inline volatile std::uint32_t& scb_hfsr() { return reg(0xE000ED2CU); }
inline volatile std::uint32_t& scb_mmfar() { return reg(0xE000ED34U); }
inline volatile std::uint32_t& scb_bfar() { return reg(0xE000ED38U); }

enum class ClockStatus : std::uint32_t {
  kPll168MHzFromHse = 0,  // the intended configuration
  kHseFailedOnHsi = 1,    // the crystal did not start: running on the 16 MHz internal oscillator
  kPllFailedOnHsi = 2,    // the PLL did not lock: running on the 16 MHz internal oscillator
};

// SYSCLK 168 MHz from HSE through the main PLL, flash wait states, APB dividers (clock.cpp). Called by the reset
// handler; the result is kept for the application (clock_status()).
ClockStatus clock_init();
ClockStatus clock_status();

// The last fault, kept in .noinit across the reset that follows it (startup.cpp).
struct FaultRecord {
  std::uint32_t magic;  // kFaultRecordMagic when the record is valid
  std::uint32_t exception;
  std::uint32_t pc;
  std::uint32_t lr;
  std::uint32_t cfsr;
  std::uint32_t hfsr;
  std::uint32_t mmfar;
  std::uint32_t bfar;
};
inline constexpr std::uint32_t kFaultRecordMagic = 0xFA017ED5U;
// The record of a fault before the last reset, or nullptr; cleared by clear_fault_record().
const FaultRecord* last_fault();
void clear_fault_record();

}  // namespace softjoint::board
