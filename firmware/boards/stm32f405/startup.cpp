// Reset and exception entry for the stm32f405: vector table (16 system + 82 external interrupts, RM0090 table 61),
// FPU, C/C++ run-time start-up, clock tree, and a fault handler that records the fault across a reset.
//
// The application defines `int main()`. Handlers are weak aliases of Fault_Handler; an application takes one over
// by defining it (e.g. `extern "C" void CAN1_RX0_IRQHandler()`). There is no semihosting on the real board (a
// bkpt without a debugger would lock the core), so a fault is recorded in .noinit and the chip resets; the next
// boot reads it with softjoint::board::last_fault() and reports it on the bus.

#include <cstdint>

#include "board.hpp"
#include "softjoint_fw/cortex_m_runtime.hpp"

int main();

extern "C" {
extern std::uint32_t __stack_top;

[[noreturn]] void Reset_Handler();
void Fault_Handler();

// Every handler the vector table names, by position. X(name) for a handler, R for a reserved slot.
#define SOFTJOINT_STM32F405_SYSTEM_VECTORS(X, R) \
  X(NMI_Handler) X(HardFault_Handler) X(MemManage_Handler) X(BusFault_Handler) X(UsageFault_Handler) R R R R \
  X(SVC_Handler) X(DebugMon_Handler) R X(PendSV_Handler) X(SysTick_Handler)
#define SOFTJOINT_STM32F405_IRQ_VECTORS(X)                                                                      \
  X(WWDG_IRQHandler) X(PVD_IRQHandler) X(TAMP_STAMP_IRQHandler) X(RTC_WKUP_IRQHandler) X(FLASH_IRQHandler)      \
  X(RCC_IRQHandler) X(EXTI0_IRQHandler) X(EXTI1_IRQHandler) X(EXTI2_IRQHandler) X(EXTI3_IRQHandler)            \
  X(EXTI4_IRQHandler) X(DMA1_Stream0_IRQHandler) X(DMA1_Stream1_IRQHandler) X(DMA1_Stream2_IRQHandler)         \
  X(DMA1_Stream3_IRQHandler) X(DMA1_Stream4_IRQHandler) X(DMA1_Stream5_IRQHandler) X(DMA1_Stream6_IRQHandler)  \
  X(ADC_IRQHandler) X(CAN1_TX_IRQHandler) X(CAN1_RX0_IRQHandler) X(CAN1_RX1_IRQHandler) X(CAN1_SCE_IRQHandler) \
  X(EXTI9_5_IRQHandler) X(TIM1_BRK_TIM9_IRQHandler) X(TIM1_UP_TIM10_IRQHandler)                                \
  X(TIM1_TRG_COM_TIM11_IRQHandler) X(TIM1_CC_IRQHandler) X(TIM2_IRQHandler) X(TIM3_IRQHandler)                 \
  X(TIM4_IRQHandler) X(I2C1_EV_IRQHandler) X(I2C1_ER_IRQHandler) X(I2C2_EV_IRQHandler) X(I2C2_ER_IRQHandler)   \
  X(SPI1_IRQHandler) X(SPI2_IRQHandler) X(USART1_IRQHandler) X(USART2_IRQHandler) X(USART3_IRQHandler)         \
  X(EXTI15_10_IRQHandler) X(RTC_Alarm_IRQHandler) X(OTG_FS_WKUP_IRQHandler) X(TIM8_BRK_TIM12_IRQHandler)       \
  X(TIM8_UP_TIM13_IRQHandler) X(TIM8_TRG_COM_TIM14_IRQHandler) X(TIM8_CC_IRQHandler)                           \
  X(DMA1_Stream7_IRQHandler) X(FSMC_IRQHandler) X(SDIO_IRQHandler) X(TIM5_IRQHandler) X(SPI3_IRQHandler)       \
  X(UART4_IRQHandler) X(UART5_IRQHandler) X(TIM6_DAC_IRQHandler) X(TIM7_IRQHandler)                            \
  X(DMA2_Stream0_IRQHandler) X(DMA2_Stream1_IRQHandler) X(DMA2_Stream2_IRQHandler) X(DMA2_Stream3_IRQHandler)  \
  X(DMA2_Stream4_IRQHandler) X(ETH_IRQHandler) X(ETH_WKUP_IRQHandler) X(CAN2_TX_IRQHandler)                    \
  X(CAN2_RX0_IRQHandler) X(CAN2_RX1_IRQHandler) X(CAN2_SCE_IRQHandler) X(OTG_FS_IRQHandler)                    \
  X(DMA2_Stream5_IRQHandler) X(DMA2_Stream6_IRQHandler) X(DMA2_Stream7_IRQHandler) X(USART6_IRQHandler)        \
  X(I2C3_EV_IRQHandler) X(I2C3_ER_IRQHandler) X(OTG_HS_EP1_OUT_IRQHandler) X(OTG_HS_EP1_IN_IRQHandler)         \
  X(OTG_HS_WKUP_IRQHandler) X(OTG_HS_IRQHandler) X(DCMI_IRQHandler) X(CRYP_IRQHandler)                         \
  X(HASH_RNG_IRQHandler) X(FPU_IRQHandler)

#define SOFTJOINT_DECLARE_WEAK(name) void name() noexcept __attribute__((weak, alias("Fault_Handler")));
#define SOFTJOINT_NOTHING
SOFTJOINT_STM32F405_SYSTEM_VECTORS(SOFTJOINT_DECLARE_WEAK, SOFTJOINT_NOTHING)
SOFTJOINT_STM32F405_IRQ_VECTORS(SOFTJOINT_DECLARE_WEAK)
#undef SOFTJOINT_DECLARE_WEAK
}

namespace {

using Handler = void (*)();
#define SOFTJOINT_ENTRY(name) name,
#define SOFTJOINT_RESERVED nullptr,
constexpr int kExternalInterrupts = 82;

}  // namespace

extern "C" __attribute__((section(".isr_vector"), used)) const Handler softjoint_vector_table[16 + kExternalInterrupts] = {
    reinterpret_cast<Handler>(&__stack_top),
    Reset_Handler,
    SOFTJOINT_STM32F405_SYSTEM_VECTORS(SOFTJOINT_ENTRY, SOFTJOINT_RESERVED)
    SOFTJOINT_STM32F405_IRQ_VECTORS(SOFTJOINT_ENTRY)
};
#undef SOFTJOINT_ENTRY
#undef SOFTJOINT_RESERVED

namespace {

__attribute__((section(".noinit"))) softjoint::board::FaultRecord g_fault_record;
// Copy of the record taken at boot, before anything can overwrite it.
softjoint::board::FaultRecord g_previous_fault;
bool g_have_previous_fault = false;

}  // namespace

namespace softjoint::board {

const FaultRecord* last_fault() { return g_have_previous_fault ? &g_previous_fault : nullptr; }

void clear_fault_record() {
  g_fault_record.magic = 0;
  g_have_previous_fault = false;
}

}  // namespace softjoint::board

extern "C" void Reset_Handler() {
  // The FPU first: the compiler may use FP registers anywhere after this (hard-float ABI).
  softjoint::board::scb_cpacr() |= (0xFU << 20);
  asm volatile("dsb\n isb" ::: "memory");
  softjoint::fw::runtime::start();  // on the 16 MHz HSI: .data is small, and constructors must not need the clock
  if (g_fault_record.magic == softjoint::board::kFaultRecordMagic) {
    g_previous_fault = g_fault_record;
    g_have_previous_fault = true;
  }
  softjoint::board::clock_init();
  main();
  // main() of a controller does not return; if it does, start over.
  softjoint::board::scb_aircr() = (0x05FAU << 16) | (1U << 2);  // VECTKEY, SYSRESETREQ
  for (;;) {
  }
}

extern "C" __attribute__((naked)) void Fault_Handler() {
  asm volatile(
      "tst lr, #4\n"
      "ite eq\n"
      "mrseq r0, msp\n"
      "mrsne r0, psp\n"
      "b softjoint_fault_record\n");
}

extern "C" [[noreturn]] __attribute__((used)) void softjoint_fault_record(const std::uint32_t* frame) {
  std::uint32_t ipsr = 0;
  asm volatile("mrs %0, ipsr" : "=r"(ipsr));
  g_fault_record = softjoint::board::FaultRecord{softjoint::board::kFaultRecordMagic,
                                                 ipsr & 0x1FFU,
                                                 frame[6],
                                                 frame[5],
                                                 softjoint::board::scb_cfsr(),
                                                 softjoint::board::scb_hfsr(),
                                                 softjoint::board::scb_mmfar(),
                                                 softjoint::board::scb_bfar()};
  asm volatile("dsb" ::: "memory");
  softjoint::board::scb_aircr() = (0x05FAU << 16) | (1U << 2);  // VECTKEY, SYSRESETREQ: the valves' safe state
  for (;;) {                                                     // is the reset state of the DAC outputs
  }
}

extern "C" [[noreturn]] void __cxa_pure_virtual() {
  // A bug; treated as a fault so that it is recorded and the board resets.
  asm volatile("udf #0");
  for (;;) {
  }
}
