#include "stm32_port.hpp"

#include "board.hpp"
#include "softjoint/protocol/protocol_constants.hpp"
#include "softjoint_fw/instruction_counter.hpp"
#include "watchdog.hpp"

namespace softjoint::board {

uint64_t Stm32Port::now_us() { return d_.clock->now_us(); }

void Stm32Port::read_sensors(fw::app::SensorReadings* readings) {
  d_.pressure->read(readings->pressure_kPa, &readings->pressure_fresh);
  d_.imu->read(&readings->imu, &readings->imu_fresh);
}

void Stm32Port::write_valves(const float command[2]) { d_.valves->write(command); }

bool Stm32Port::receive_system_frame(protocol::CanFrame* frame) {
  return d_.can->receive(frame, nullptr, 0) == hal::CanStatus::kOk;
}

bool Stm32Port::send_system_frame(const protocol::CanFrame& frame) {
  // Never wait in the tick: three mailboxes drain a frame every ~130 us at 1 Mbit/s.
  return d_.can->send(frame, 0) == hal::CanStatus::kOk;
}

bool Stm32Port::receive_plant_frame(protocol::CanFrame*) { return false; }
bool Stm32Port::send_plant_frame(const protocol::CanFrame&) { return false; }

void Stm32Port::request_mpc() { reg(0xE000ED04U) = 1U << 28; }  // ICSR.PENDSVSET

void Stm32Port::kick_watchdog() { watchdog::kick(); }

fw::app::StoredRecord Stm32Port::load_parameters(fw::app::ParameterRecord* record) {
  size_t count = 0;
  last_param_status_ =
      d_.params->load(protocol::kParamSchemaVersion, record->entries, fw::app::kMaxParamEntries, &count);
  if (last_param_status_ == ParamFlashStatus::kOk) {
    record->count = static_cast<int>(count);
    return fw::app::StoredRecord::kLoaded;
  }
  // An erased sector is a first boot; anything else there is a refused record (boot status: record_status()).
  return d_.params->record_status() == ParamRecordStatus::kErased ? fw::app::StoredRecord::kNone
                                                                  : fw::app::StoredRecord::kRefused;
}

bool Stm32Port::store_parameters(const fw::app::ParameterRecord& record) {
  const size_t count = record.count < 0 ? 0 : static_cast<size_t>(record.count);
  last_param_status_ = d_.params->save(protocol::kParamSchemaVersion, record.entries, count);
  return last_param_status_ == ParamFlashStatus::kOk;
}

uint32_t Stm32Port::work_counter() { return fw::icount::ticks(); }
uint32_t Stm32Port::work_per_count() { return fw::icount::instructions_per_tick(); }
uint32_t Stm32Port::work_per_second() { return kSystemClockHz; }

}  // namespace softjoint::board
