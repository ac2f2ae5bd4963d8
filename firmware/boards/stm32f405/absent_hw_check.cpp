// fw_stm32f405_absent_hw: the drivers on QEMU's netduinoplus2 (an STM32F405 that models TIM2-5, SPI1 and flash as
// ROM, but no bxCAN, DAC, DMA, IWDG or flash controller, and nothing on SPI1). What it proves: every driver's
// waits are bounded, so a board with a missing part still boots and says what is missing; the SRAM-resident
// erase routine of the parameter store is reached and returns. Statuses are printed over semihosting and
// checked by tests/stm32f405_board. Never flashed (semihosting).
#include <cstdint>

#include "bxcan.hpp"
#include "imu_spi.hpp"
#include "param_flash.hpp"
#include "pressure_adc.hpp"
#include "softjoint/protocol/protocol_constants.hpp"
#include "softjoint_fw/app/watchdog_timeout.hpp"
#include "softjoint_fw/semihosting.hpp"
#include "timers.hpp"
#include "valve_dac.hpp"
#include "watchdog.hpp"

namespace {

softjoint::board::MicrosecondClock g_clock;
softjoint::board::Bxcan1 g_can(&g_clock);
softjoint::board::ImuSpi g_imu(&g_clock);
softjoint::board::ValveDac g_valves;
softjoint::board::PressureAdc g_pressure;
softjoint::board::ParamFlash g_params;

}  // namespace

int main() {
  using namespace softjoint;
  fw::semihosting::ConsolePrinter out;
  out.line("fw_stm32f405_absent_hw");
  g_clock.start();
  const uint64_t t0 = g_clock.now_us();
  for (volatile int i = 0; i < 100000; i = i + 1) {
  }
  out.value("clock_advances", g_clock.now_us() > t0);

  out.value("valves_status", static_cast<uint32_t>(g_valves.open(board::ValveDacParams{})));
  out.value("valve0_code_after_open", static_cast<uint32_t>(g_valves.last_code(0)));

  out.value("pressure_status", static_cast<uint32_t>(g_pressure.open(board::PressureAdcSettings{})));
  float kPa[2] = {0.0f, 0.0f};
  bool fresh = true;
  g_pressure.read(kPa, &fresh);
  out.value("pressure_fresh_without_dma", fresh);

  out.value("imu_status", static_cast<uint32_t>(g_imu.open(board::icm42688::Config{})));
  out.hex("imu_who_am_i", g_imu.who_am_i());
  estimation::ImuSample sample;
  g_imu.read(&sample, &fresh);
  out.value("imu_fresh", fresh);

  board::BxcanSettings can;
  out.value("can_status", static_cast<uint32_t>(g_can.open(can)));
  protocol::CanFrame frame;
  out.value("can_send_status", static_cast<uint32_t>(g_can.send(frame, 0)));

  board::IwdgSettings iwdg;
  out.value("watchdog_status", static_cast<uint32_t>(board::watchdog::start(fw::app::kWatchdogTimeout_us, &iwdg)));
  out.value("watchdog_reload", iwdg.reload);

  fw::app::ParameterEntry entries[fw::app::kMaxParamEntries];
  size_t count = 0;
  g_params.load(protocol::kParamSchemaVersion, entries, fw::app::kMaxParamEntries, &count);
  out.value("param_load_record_status", static_cast<uint32_t>(g_params.record_status()));
  const fw::app::ParameterEntry one[1] = {{2, 100.0f}};
  out.value("param_save_status", static_cast<uint32_t>(g_params.save(protocol::kParamSchemaVersion, one, 1)));
  out.line("absent_hw_check done");
  fw::semihosting::exit(0);
}
