#pragma once
// mps2_an386 (QEMU -machine mps2-an386): the peripherals this project uses, at their AN386 addresses.

#include <cstdint>

namespace softjoint::board {

// Main clock of the FPGA image; the CPU, SysTick (processor clock) and the APB peripherals run from it.
inline constexpr std::uint32_t kSystemClockHz = 25'000'000;

// CMSDK APB timer (ARM DDI0479C, section 4.4).
struct CmsdkTimer {
  volatile std::uint32_t ctrl;       // bit 0: enable, bit 3: interrupt enable
  volatile std::uint32_t value;      // counts down at PCLK, reloads from `reload` at zero
  volatile std::uint32_t reload;
  volatile std::uint32_t intstatus;  // write 1 to clear
};
inline CmsdkTimer& timer0() { return *reinterpret_cast<CmsdkTimer*>(0x40000000U); }  // IRQ 8
inline CmsdkTimer& timer1() { return *reinterpret_cast<CmsdkTimer*>(0x40001000U); }  // IRQ 9: instruction counter

// System control block registers for fault reports.
inline volatile std::uint32_t& scb_cpacr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000ED88U); }
inline volatile std::uint32_t& scb_cfsr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000ED28U); }
inline volatile std::uint32_t& scb_hfsr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000ED2CU); }
inline volatile std::uint32_t& scb_mmfar() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000ED34U); }
inline volatile std::uint32_t& scb_bfar() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000ED38U); }

}  // namespace softjoint::board
