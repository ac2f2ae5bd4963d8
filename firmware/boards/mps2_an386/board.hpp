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

// CMSDK APB UART (ARM DDI0479C, section 4.2). QEMU holds received bytes back while RXFULL is set (no loss when
// the guest polls slowly) and does not model the baud rate.
struct CmsdkUart {
  volatile std::uint32_t data;
  volatile std::uint32_t state;      // bit 0: TX buffer full, bit 1: RX buffer full, bits 2/3: overruns (write 1)
  volatile std::uint32_t ctrl;       // bit 0: TX enable, bit 1: RX enable
  volatile std::uint32_t intstatus;
  volatile std::uint32_t bauddiv;    // >= 16
};
inline CmsdkUart& uart0() { return *reinterpret_cast<CmsdkUart*>(0x40004000U); }  // QEMU -serial #1

// SysTick (ARMv7-M ARM B3.3) and the SCB registers the scheduling uses.
struct SysTickRegs {
  volatile std::uint32_t csr;    // bit 0: enable, bit 1: interrupt, bit 2: processor clock
  volatile std::uint32_t rvr;    // reload (24 bit)
  volatile std::uint32_t cvr;    // current value, write clears
  volatile std::uint32_t calib;
};
inline SysTickRegs& systick() { return *reinterpret_cast<SysTickRegs*>(0xE000E010U); }
inline volatile std::uint32_t& scb_icsr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000ED04U); }
inline constexpr std::uint32_t kIcsrPendSvSet = 1U << 28;
inline constexpr std::uint32_t kIcsrPendStSet = 1U << 26;
// SHPR3: bits 23..16 PendSV priority, bits 31..24 SysTick priority (the M4 implements the top 3 bits).
inline volatile std::uint32_t& scb_shpr3() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000ED20U); }

// System control block registers for fault reports.
inline volatile std::uint32_t& scb_cpacr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000ED88U); }
inline volatile std::uint32_t& scb_cfsr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000ED28U); }
inline volatile std::uint32_t& scb_hfsr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000ED2CU); }
inline volatile std::uint32_t& scb_mmfar() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000ED34U); }
inline volatile std::uint32_t& scb_bfar() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000ED38U); }

}  // namespace softjoint::board
