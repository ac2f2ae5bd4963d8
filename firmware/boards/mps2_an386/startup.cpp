// Reset and exception entry for mps2_an386: vector table, C/C++ runtime start-up, fault reports over semihosting.
//
// The application defines `int main()`; its return value becomes QEMU's exit status. Interrupt handlers are weak
// aliases of the fault handler (an unexpected interrupt is a bug and is reported as one); an application takes one
// over by defining e.g. `extern "C" void SysTick_Handler()`.

#include <cstdint>

#include "board.hpp"
#include "softjoint_fw/cortex_m_runtime.hpp"
#include "softjoint_fw/semihosting.hpp"

int main();

extern "C" {
extern std::uint32_t __stack_top;

[[noreturn]] void Reset_Handler();
void Fault_Handler();
#define SOFTJOINT_WEAK_HANDLER(name) void name() noexcept __attribute__((weak, alias("Fault_Handler")))
SOFTJOINT_WEAK_HANDLER(NMI_Handler);
SOFTJOINT_WEAK_HANDLER(HardFault_Handler);
SOFTJOINT_WEAK_HANDLER(MemManage_Handler);
SOFTJOINT_WEAK_HANDLER(BusFault_Handler);
SOFTJOINT_WEAK_HANDLER(UsageFault_Handler);
SOFTJOINT_WEAK_HANDLER(SVC_Handler);
SOFTJOINT_WEAK_HANDLER(DebugMon_Handler);
SOFTJOINT_WEAK_HANDLER(PendSV_Handler);
SOFTJOINT_WEAK_HANDLER(SysTick_Handler);
// External interrupts of AN386 (QEMU hw/arm/mps2.c): each UART has an RX and a TX line.
SOFTJOINT_WEAK_HANDLER(UART0RX_Handler);
SOFTJOINT_WEAK_HANDLER(UART0TX_Handler);
SOFTJOINT_WEAK_HANDLER(UART1RX_Handler);
SOFTJOINT_WEAK_HANDLER(UART1TX_Handler);
SOFTJOINT_WEAK_HANDLER(UART2RX_Handler);
SOFTJOINT_WEAK_HANDLER(UART2TX_Handler);
SOFTJOINT_WEAK_HANDLER(TIMER0_Handler);
SOFTJOINT_WEAK_HANDLER(TIMER1_Handler);
SOFTJOINT_WEAK_HANDLER(DUALTIMER_Handler);
SOFTJOINT_WEAK_HANDLER(UARTOVF_Handler);
#undef SOFTJOINT_WEAK_HANDLER
}

namespace {

using Handler = void (*)();
constexpr int kExternalInterrupts = 32;

}  // namespace

// Cortex-M vector table: initial SP, then the exception handlers by exception number.
extern "C" __attribute__((section(".isr_vector"), used)) const Handler softjoint_vector_table[16 + kExternalInterrupts] = {
    reinterpret_cast<Handler>(&__stack_top),
    Reset_Handler,
    NMI_Handler,
    HardFault_Handler,
    MemManage_Handler,
    BusFault_Handler,
    UsageFault_Handler,
    nullptr, nullptr, nullptr, nullptr,  // reserved
    SVC_Handler,
    DebugMon_Handler,
    nullptr,  // reserved
    PendSV_Handler,
    SysTick_Handler,
    // IRQ 0..
    UART0RX_Handler, UART0TX_Handler, UART1RX_Handler, UART1TX_Handler, UART2RX_Handler, UART2TX_Handler,
    Fault_Handler,  // 6 GPIO 0
    Fault_Handler,  // 7 GPIO 1
    TIMER0_Handler, TIMER1_Handler, DUALTIMER_Handler,
    Fault_Handler,  // 11 SPI
    UARTOVF_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
};

extern "C" void Reset_Handler() {
  // The FPU first: the compiler may use FP registers anywhere after this (hard-float ABI).
  softjoint::board::scb_cpacr() |= (0xFU << 20);  // CP10, CP11: full access
  asm volatile("dsb\n isb" ::: "memory");
  softjoint::fw::runtime::start();  // paints the stack, copies .data, zeroes .bss, runs constructors
  softjoint::fw::semihosting::exit(main());
}

extern "C" __attribute__((naked)) void Fault_Handler() {
  // Hand the stacked exception frame (MSP or PSP, by EXC_RETURN bit 2) and EXC_RETURN to the reporter.
  asm volatile(
      "tst lr, #4\n"
      "ite eq\n"
      "mrseq r0, msp\n"
      "mrsne r0, psp\n"
      "mov r1, lr\n"
      "b softjoint_fault_report\n");
}

namespace {

const char* exception_name(std::uint32_t exception) {
  switch (exception) {
    case 2: return "NMI";
    case 3: return "HardFault";
    case 4: return "MemManage";
    case 5: return "BusFault";
    case 6: return "UsageFault";
    case 11: return "SVCall";
    case 12: return "DebugMonitor";
    case 14: return "PendSV";
    case 15: return "SysTick";
    default: return exception >= 16 ? "unexpected interrupt" : "reserved exception";
  }
}

}  // namespace

// Prints what a debugger would show first and exits with status 128 + exception number (131 for a HardFault),
// so that a test running the image sees the fault as a failure with its reason in the log.
extern "C" [[noreturn]] __attribute__((used)) void softjoint_fault_report(const std::uint32_t* frame,
                                                                         std::uint32_t exc_return) {
  std::uint32_t ipsr = 0;
  asm volatile("mrs %0, ipsr" : "=r"(ipsr));
  const std::uint32_t exception = ipsr & 0x1FFU;
  softjoint::fw::semihosting::ConsolePrinter out;
  out.write("FAULT ");
  out.line(exception_name(exception));
  out.value("fault.exception", exception);
  out.hex("fault.pc", frame[6]);
  out.hex("fault.lr", frame[5]);
  out.hex("fault.xpsr", frame[7]);
  out.hex("fault.exc_return", exc_return);
  out.hex("fault.cfsr", softjoint::board::scb_cfsr());
  out.hex("fault.hfsr", softjoint::board::scb_hfsr());
  out.hex("fault.mmfar", softjoint::board::scb_mmfar());
  out.hex("fault.bfar", softjoint::board::scb_bfar());
  softjoint::fw::semihosting::exit(static_cast<int>(128U + exception));
}

// A pure virtual call can only come from a bug (a call during construction); libsupc++'s version would pull in
// std::terminate and the unwinder.
extern "C" [[noreturn]] void __cxa_pure_virtual() {
  softjoint::fw::semihosting::write0("FAULT pure virtual call\n");
  softjoint::fw::semihosting::exit(127);
}
