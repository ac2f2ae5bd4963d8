#pragma once
// The application's BoardPort (firmware/app) on the stm32f405: the drivers of this directory behind the
// interface JointApp runs on. Real board: no plant I/O bus (the sensors and valves are wired), the system bus is
// bxCAN1, the MPC context is PendSV, the work counter is the DWT cycle counter (cycles at 168 MHz).

#include <cstdint>

#include "bxcan.hpp"
#include "imu_spi.hpp"
#include "param_flash.hpp"
#include "pressure_adc.hpp"
#include "softjoint_fw/app/board_port.hpp"
#include "timers.hpp"
#include "valve_dac.hpp"

namespace softjoint::board {

struct Stm32Drivers {
  MicrosecondClock* clock;
  Bxcan1* can;
  ValveDac* valves;
  PressureAdc* pressure;
  ImuSpi* imu;
  ParamFlash* params;
};

class Stm32Port final : public fw::app::BoardPort {
 public:
  explicit Stm32Port(const Stm32Drivers& drivers) : d_(drivers) {}

  uint64_t now_us() override;
  void read_sensors(fw::app::SensorReadings* readings) override;
  void write_valves(const float command[2]) override;
  bool receive_system_frame(protocol::CanFrame* frame) override;
  bool send_system_frame(const protocol::CanFrame& frame) override;
  bool receive_plant_frame(protocol::CanFrame* frame) override;
  bool send_plant_frame(const protocol::CanFrame& frame) override;
  void request_mpc() override;
  void kick_watchdog() override;
  fw::app::StoredRecord load_parameters(fw::app::ParameterRecord* record) override;
  bool store_parameters(const fw::app::ParameterRecord& record) override;
  uint32_t work_counter() override;
  uint32_t work_per_count() override;
  uint32_t work_per_second() override;

  ParamFlashStatus last_param_status() const { return last_param_status_; }

 private:
  Stm32Drivers d_;
  ParamFlashStatus last_param_status_ = ParamFlashStatus::kOk;
};

}  // namespace softjoint::board
