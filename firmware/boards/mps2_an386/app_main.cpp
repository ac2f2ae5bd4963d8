// softjoint_mps2_an386: the joint's firmware on QEMU's mps2-an386, the same JointApp as every board.
//
//   SysTick (priority 2 of 8) runs JointApp::inner_tick(): in free-running mode from its counter at 1 kHz; in
//     lockstep mode (semihosting argument "lockstep") the counter is off and the SLCAN link pends SysTick in
//     software (ICSR.PENDSTSET) for every lockstep_tick frame, after the frames before it were queued.
//   PendSV (lowest priority) runs JointApp::mpc_work() when the inner tick posted an MPC request: the inner tick
//     preempts it, never the reverse.
//   The main loop (thread mode, below both) polls the SLCAN link on UART0 and sleeps (WFI) when idle; the UART
//     receive interrupt only wakes it.
//   The UART link is a TCP socket in QEMU: run it with nodelay=on, or Nagle's algorithm on QEMU's one-byte writes
//     against the peer's delayed ACK costs ~40 ms per lockstep tick.
//   On an SLCAN close ('C') the run's statistics are printed on the semihosting console; with the argument
//     "exit-on-close" the emulation then ends with status 0.
//   "watchdog" (free running only): the CMSDK APB watchdog (cmsdk_watchdog.hpp) resets the board
//     fw::app::kWatchdogTimeout_us after the last kick of an inner tick: its NMI half-way records the cause, the
//     image boots again disarmed and vented and reports reset_cause watchdog in every heartbeat. Not by default:
//     while the guest sleeps, QEMU's -icount clock follows the host's, so a host that does not schedule QEMU for
//     50 ms looks like a hung tick (run it with -icount shift=0,sleep=off to be immune). Lockstep never arms it
//     (the plant paces the ticks over a host socket). The stm32f405 arms its IWDG always.
//   "watchdog-test" (with "watchdog"): the inner tick hangs at its kWatchdogTestHangTick-th tick after a power-on
//     boot (not after the watchdog's reset), for tests/pil/watchdog_test.py.
//
// Run it: qemu-system-arm -machine mps2-an386 -nographic -monitor none -icount shift=0
//   -semihosting-config enable=on,target=native,arg=sj,arg=lockstep,arg=exit-on-close
//   -serial tcp:127.0.0.1:PORT,server=on,wait=on,nodelay=on -kernel softjoint_mps2_an386.elf

#include "cmsdk_watchdog.hpp"
#include "mps2_port.hpp"
#include "softjoint/joint/parameter_table.hpp"
#include "softjoint_fw/app/joint_app.hpp"
#include "softjoint_fw/app/watchdog_timeout.hpp"
#include "softjoint_fw/instruction_counter.hpp"
#include "softjoint_fw/semihosting.hpp"
#include "softjoint_fw/stack_paint.hpp"

namespace {

using namespace softjoint;

board::SlcanLink g_link(board::uart0());
board::Mps2Port g_port(&g_link);
joint::JointController g_controller;  // static: it holds the MPC's matrices
fw::app::JointApp g_app(&g_port, &g_controller);
bool g_lockstep = false;
std::uint32_t g_boot_stack_bytes = 0;
protocol::ResetCause g_reset_cause = protocol::ResetCause::kPowerOn;
// watchdog-test: the tick that hangs (300 ms after the boot: several heartbeats went out before it).
constexpr std::uint32_t kWatchdogTestHangTick = 300;
bool g_hang_test = false;

void pend_inner_tick() { board::scb_icsr() = board::kIcsrPendStSet; }


inline volatile std::uint32_t& nvic_iser0() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E100U); }

void print_stats() {
  fw::semihosting::ConsolePrinter out;
  const fw::app::AppStats& s = g_app.stats();
  const joint::JointNodeCounters& c = g_app.node().counters();
  const board::SlcanLinkCounters& l = g_link.counters();
  out.line("softjoint_mps2_an386 statistics");
  out.value("ticks", s.ticks);
  out.value("lockstep_ticks", s.lockstep_ticks);
  out.value("tick_instructions_max", s.tick_work_max);
  out.value("tick_instructions_mean", s.ticks == 0 ? 0.0 : static_cast<double>(s.tick_work_total) / s.ticks);
  // The longest ticks and what they did (fw::app::TickProfile): worst_tick_<rank>_<field>, rank 0 the longest.
  for (int i = 0; i < fw::app::kWorstTicks; ++i) {
    const fw::app::TickProfile& w = s.worst_ticks[i];
    const auto field = [&](const char* name, std::uint32_t v) {
      char label[40] = "worst_tick_";
      std::size_t n = 11;
      label[n++] = static_cast<char>('0' + i);
      while (*name != '\0' && n + 1 < sizeof label) label[n++] = *name++;
      label[n] = '\0';
      out.value(label, v);
    };
    field("_index", w.tick);
    field("_instructions", w.work);
    field("_plant_rx", w.plant_rx_work);
    field("_system_rx", w.system_rx_work);
    field("_control", w.control_work);
    field("_tx", w.tx_work);
    field("_plant_frames", w.plant_frames);
    field("_system_frames", w.system_frames);
    field("_frames_sent", w.frames_sent);
    field("_events", w.events);
  }
  out.value("mpc_solves", s.mpc_work.count());
  out.value("mpc_instructions_min", s.mpc_work.min());
  out.value("mpc_instructions_median", s.mpc_work.median());
  out.value("mpc_instructions_max", s.mpc_work.max());
  out.value("mpc_requests", s.mpc_requests);
  out.value("mpc_applied", s.mpc_applied);
  out.value("mpc_overruns", s.mpc_overruns);
  out.value("mpc_budget_exhausted", s.mpc_budget_exhausted);
  out.value("mpc_over_budget", s.mpc_over_budget);
  out.value("mpc_overruns_168MHz", s.mpc_overruns_target);
  out.value("tick_overruns", s.tick_overruns);
  out.value("node_overruns", c.overruns);
  out.value("tx_dropped", s.tx_dropped);
  out.value("frames_received", c.frames_received);
  out.value("malformed_frames", c.malformed_frames);
  out.value("slcan_frames_in", l.frames_in);
  out.value("slcan_frames_out", l.frames_out);
  out.value("slcan_bad_lines", l.bad_lines);
  out.value("slcan_rx_dropped", l.rx_dropped);
  out.value("reset_cause", static_cast<std::uint32_t>(g_reset_cause));
  out.value("watchdog_kicks", g_port.watchdog_kicks());
  out.value("state", static_cast<std::uint32_t>(g_app.node().controller().status().state));
  out.hex("latched_faults", g_app.node().controller().status().latched_faults);
  out.value("stack_high_water_boot_bytes", g_boot_stack_bytes);
  out.value("stack_high_water_run_bytes", fw::stack::high_water_bytes());  // since the boot
  out.value("stack_size_bytes", fw::stack::size_bytes());
  out.line("end of statistics");
}

}  // namespace

extern "C" void SysTick_Handler() {
  if (!g_lockstep) g_port.count_tick();
  if (g_hang_test && g_app.stats().ticks == kWatchdogTestHangTick) {
    for (;;) asm volatile("" ::: "memory");  // the hung inner tick: no kick any more
  }
  g_app.inner_tick();
}

// The watchdog's first expiry (AN386 wires it to the NMI): the inner tick has stopped. Record why for the next
// boot; the reset follows at the second expiry. Any other NMI is a fault.
extern "C" void NMI_Handler() {
  if (!board::watchdog::note_expiry()) {
    fw::semihosting::write0("FAULT NMI not from the watchdog\n");
    fw::semihosting::exit(130);
  }
  fw::semihosting::write0("watchdog: the inner tick stopped kicking; reset at the second expiry\n");
}

extern "C" void PendSV_Handler() { g_app.mpc_work(); }

// Only wakes the main loop's WFI; the byte stays in the UART for the main loop to read.
extern "C" void UART0RX_Handler() { board::uart0().intstatus = 0x2U; }



int main() {
  fw::icount::start();
  char cmdline[128];
  board::semihosting_command_line(cmdline, sizeof cmdline);
  g_lockstep = board::has_word(cmdline, "lockstep");
  const bool exit_on_close = board::has_word(cmdline, "exit-on-close");
  g_reset_cause = board::watchdog::take_reset_cause();
  const bool watchdog = !g_lockstep && board::has_word(cmdline, "watchdog");
  g_hang_test = watchdog && board::has_word(cmdline, "watchdog-test") &&
                g_reset_cause == protocol::ResetCause::kPowerOn;

  const joint::ControllerConfig config;  // the table's defaults (joint/parameter_table.hpp)
  joint::JointNodeSettings settings;
  settings.firmware_build = joint::default_configuration_hash();
  settings.reset_cause = g_reset_cause;
  const joint::ConfigError boot = g_app.boot(config, settings);
  fw::semihosting::ConsolePrinter out;
  out.line(g_lockstep ? "softjoint_mps2_an386: lockstep" : "softjoint_mps2_an386: free running at 1 kHz");
  out.value("boot_config_error", static_cast<std::uint32_t>(boot));
  out.value("reset_cause", static_cast<std::uint32_t>(g_reset_cause));
  // The boot (JointController::configure) is the deepest stack of the run; paint again so that the statistics
  // also show what the running joint (main loop + SysTick + PendSV, all on the main stack) needs. Nothing below
  // SP is live here and no interrupt is enabled yet.
  g_boot_stack_bytes = fw::stack::high_water_bytes();
  out.value("stack_high_water_boot_bytes", g_boot_stack_bytes);
  fw::stack::paint();

  // SysTick above PendSV: priority bytes 0x40 and 0xE0 (the M4 keeps the top 3 bits).
  board::scb_shpr3() = (0x40U << 24) | (0xE0U << 16);
  g_link.init(115200);
  if (g_lockstep) g_link.set_lockstep_hook(pend_inner_tick);
  board::uart0().ctrl = board::uart0().ctrl | 0x8U;  // RX interrupt: wakes the WFI below
  nvic_iser0() = 1U << 0;                            // IRQ 0: UART0 RX
  if (!g_lockstep) {
    board::systick().rvr = board::kSystemClockHz / 1000U - 1U;
    board::systick().cvr = 0U;
    board::systick().csr = 0x7U;  // processor clock, interrupt, enable
    if (watchdog) board::watchdog::start(fw::app::kWatchdogTimeout_us);
  }
  for (;;) {
    g_link.poll(64);
    g_app.background();
    if (g_link.take_close()) {
      print_stats();
      if (exit_on_close) fw::semihosting::exit(0);
    }
    // Sleep until the next interrupt unless a byte is already waiting. With PRIMASK set an interrupt that comes
    // between the check and the WFI still ends the WFI (it is taken at cpsie).
    asm volatile("cpsid i" ::: "memory");
    if ((board::uart0().state & 0x2U) == 0U && g_link.tx().size() == 0) asm volatile("wfi");
    asm volatile("cpsie i" ::: "memory");
  }
}
