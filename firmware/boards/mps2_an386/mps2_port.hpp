#pragma once
// JointApp's BoardPort on mps2_an386 in QEMU: no sensors or valves of its own -- the plant I/O frames on the SLCAN
// link are its wiring -- SysTick counts the time in free-running mode, PendSV runs the MPC, the APB timer 1
// instruction counter measures the work, the CMSDK watchdog is kicked at the end of every inner tick (once
// started: free-running mode only, see app_main.cpp), and the parameters live in RAM (QEMU has no persistent flash
// here).

#include "cmsdk_watchdog.hpp"
#include "slcan_link.hpp"
#include "softjoint_fw/app/board_port.hpp"

namespace softjoint::board {

class Mps2Port final : public fw::app::BoardPort {
 public:
  explicit Mps2Port(SlcanLink* link) : link_(link) {}

  // SysTick_Handler calls this first in free-running mode: one more millisecond.
  void count_tick() { ++ticks_; }
  uint32_t watchdog_kicks() const { return kicks_; }

  uint64_t now_us() override { return ticks_ * 1000U; }
  void read_sensors(fw::app::SensorReadings* readings) override { *readings = fw::app::SensorReadings{}; }
  void write_valves(const float command[2]) override {
    last_valve_[0] = command[0];
    last_valve_[1] = command[1];
  }
  bool receive_system_frame(protocol::CanFrame* frame) override { return link_->system_rx().pop(frame); }
  bool send_system_frame(const protocol::CanFrame& frame) override { return link_->tx().push(frame); }
  bool receive_plant_frame(protocol::CanFrame* frame) override { return link_->plant_rx().pop(frame); }
  bool send_plant_frame(const protocol::CanFrame& frame) override { return link_->tx().push(frame); }
  void request_mpc() override { scb_icsr() = kIcsrPendSvSet; }
  void kick_watchdog() override {
    ++kicks_;
    watchdog::kick();
  }
  fw::app::StoredRecord load_parameters(fw::app::ParameterRecord* record) override {
    if (!stored_) return fw::app::StoredRecord::kNone;
    *record = record_;
    return fw::app::StoredRecord::kLoaded;
  }
  bool store_parameters(const fw::app::ParameterRecord& record) override {
    record_ = record;
    stored_ = true;
    return true;
  }
  uint32_t work_counter() override;
  uint32_t work_per_count() override;
  uint32_t work_per_second() override { return 1'000'000'000U; }  // -icount shift=0: 1 ns per instruction

 private:
  SlcanLink* link_;
  volatile uint64_t ticks_ = 0;
  uint32_t kicks_ = 0;
  float last_valve_[2] = {-1.0f, -1.0f};
  fw::app::ParameterRecord record_;
  bool stored_ = false;
};

// The semihosting command line (SYS_GET_CMDLINE; QEMU: -semihosting-config ...,arg=A,arg=B). False if none.
bool semihosting_command_line(char* buffer, std::size_t capacity);
// True when the space-separated word occurs in text.
bool has_word(const char* text, const char* word);

}  // namespace softjoint::board
