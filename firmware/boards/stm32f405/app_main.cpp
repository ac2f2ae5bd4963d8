// softjoint_stm32f405: the joint's firmware on the valve controller board, the same JointApp as every board.
//
//   TIM7 (1 kHz, NVIC priority 1) runs JointApp::inner_tick(): pressures (ADC/DMA), IMU (SPI), commands (CAN),
//     filter, supervisor, PID loops, the DACs, outgoing frames, the watchdog kick.
//   PendSV (priority 15, the lowest) runs JointApp::mpc_work() when the tick asked for it.
//   CAN1 RX0/SCE and the ADC's DMA (priority 0) only move data into rings and count events.
//   Thread mode: JointApp::background() (parameter saves, only while disarmed), the node filter after a node_id
//     change, the status LED; WFI otherwise.
// Boot order: valves vented first (DACs loaded with the vent code before the drivers are enabled), then sensors,
// the application (which restores the stored parameters), the bus with the node's filter, the watchdog, the tick.

#include <cstdint>

#include "board.hpp"
#include "bxcan.hpp"
#include "gpio.hpp"
#include "imu_spi.hpp"
#include "param_flash.hpp"
#include "pins.hpp"
#include "pressure_adc.hpp"
#include "softjoint/joint/parameter_table.hpp"
#include "softjoint_fw/app/joint_app.hpp"
#include "softjoint_fw/app/watchdog_timeout.hpp"
#include "softjoint_fw/instruction_counter.hpp"
#include "softjoint_fw/stack_paint.hpp"
#include "stm32_port.hpp"
#include "timers.hpp"
#include "valve_dac.hpp"
#include "watchdog.hpp"

namespace {

using namespace softjoint;

constexpr uint32_t kTickPriority = 1;
constexpr uint32_t kIoPriority = 0;

board::MicrosecondClock g_clock;
board::Bxcan1 g_can(&g_clock);
board::ValveDac g_valves;
board::PressureAdc g_pressure;
board::ImuSpi g_imu(&g_clock);
board::ParamFlash g_params;
board::Stm32Port g_port(board::Stm32Drivers{&g_clock, &g_can, &g_valves, &g_pressure, &g_imu, &g_params});
joint::JointController g_controller;  // static: it holds the MPC's matrices
fw::app::JointApp g_app(&g_port, &g_controller);

}  // namespace

// What came up and what did not, for a debugger (and the LED's fast blink). A missing IMU or sensor is not a boot
// failure: the supervisor latches imu_stale / pressure_stale and the joint stays vented, answering on the bus.
struct BoardBootStatus {
  uint32_t clock;  // board::ClockStatus
  uint32_t valves;
  uint32_t pressure;
  uint32_t imu;
  uint32_t imu_who_am_i;
  uint32_t can;
  uint32_t config;
  uint32_t params;
  uint32_t watchdog;
  uint32_t watchdog_reset;  // the previous reset came from the IWDG
};
volatile BoardBootStatus g_boot_status;
volatile uint32_t g_stack_high_water_bytes = 0;

extern "C" void PendSV_Handler() { g_app.mpc_work(); }

int main() {
  g_clock.start();
  fw::icount::start();
  g_boot_status.clock = static_cast<uint32_t>(board::clock_status());
  g_boot_status.watchdog_reset = board::watchdog::last_reset_was_watchdog() ? 1U : 0U;
  board::watchdog::clear_reset_flags();
  board::gpio::write(board::pins::kStatusLed, true);  // off
  board::gpio::configure(board::pins::kStatusLed, board::gpio::Mode::kOutput);

  g_boot_status.valves = static_cast<uint32_t>(g_valves.open(board::ValveDacParams{}));
  board::PressureAdcSettings pressure;
  pressure.dma_priority = kIoPriority;
  g_boot_status.pressure = static_cast<uint32_t>(g_pressure.open(pressure));
  g_boot_status.imu = static_cast<uint32_t>(g_imu.open(board::icm42688::Config{}));
  g_boot_status.imu_who_am_i = g_imu.who_am_i();

  const joint::ControllerConfig config;  // the table's defaults (joint/parameter_table.hpp)
  joint::JointNodeSettings settings;
  settings.firmware_build = joint::default_configuration_hash();
  settings.reset_cause = g_boot_status.watchdog_reset != 0U ? protocol::ResetCause::kWatchdog : protocol::ResetCause::kPowerOn;
  g_boot_status.config = static_cast<uint32_t>(g_app.boot(config, settings));
  g_boot_status.params = static_cast<uint32_t>(g_params.record_status());

  board::BxcanSettings can;
  can.node_id = g_app.node().settings().node_id;  // after boot: a stored node_id applies
  can.rx_priority = kIoPriority;
  g_boot_status.can = static_cast<uint32_t>(g_can.open(can));
  uint8_t filtered_node = can.node_id;

  // SHPR3 [23:16]: PendSV at the lowest priority, below the tick.
  board::reg(0xE000ED20U) = (board::reg(0xE000ED20U) & ~(0xFFU << 16)) | (0xF0U << 16);
  g_boot_status.watchdog = static_cast<uint32_t>(board::watchdog::start(fw::app::kWatchdogTimeout_us, nullptr));
  board::tick_timer_start(1000, kTickPriority, [] { g_app.inner_tick(); });

  const bool degraded = g_boot_status.valves != 0 || g_boot_status.pressure != 0 || g_boot_status.imu != 0 ||
                        g_boot_status.can != 0 || g_boot_status.config != 0;
  const uint32_t blink_ticks = degraded ? 100U : 500U;
  for (;;) {
    g_app.background();
    const uint8_t node = g_app.node().settings().node_id;
    if (node != filtered_node) {
      const hal::CanFilter filter = board::node_filter(node);
      if (g_can.set_filters(&filter, 1) == hal::CanStatus::kOk) filtered_node = node;
    }
    board::gpio::write(board::pins::kStatusLed, (g_app.stats().ticks / blink_ticks) % 2U == 0U);
    g_stack_high_water_bytes = fw::stack::high_water_bytes();
    asm volatile("wfi");
  }
}
