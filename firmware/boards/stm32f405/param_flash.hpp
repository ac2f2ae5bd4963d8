#pragma once
// Parameter storage in flash sector 11 (0x080E0000, 128 KiB; RM0090 3.3 table 5), which the linker script keeps
// out of the image (FLASH is 896 KiB). The record format is firmware/app's param_record.hpp (shared with the Linux
// controller node's parameter file): magic, schema version, length, payload, CRC-32.
//
// save(): unlock (FLASH_KEYR), sector erase, word-by-word programming (PSIZE x32, 2.7..3.6 V), lock, flush the
// data cache, read back and compare. The erase takes ~1 s typical and up to 2 s (DS8626, 128 KiB sector at x32),
// and this single-bank part stalls every fetch from flash meanwhile; so the wait runs from SRAM with interrupts
// masked and kicks the watchdog itself. Only call it while the joint is disarmed (vented): the inner tick does not
// run during the erase. Every wait is bounded; a failure leaves the sector erased or half written, which load()
// then refuses (bad CRC / erased) and the defaults are used.

#include <cstddef>
#include <cstdint>

#include "softjoint_fw/app/param_record.hpp"

namespace softjoint::board {

using fw::app::ParameterEntry;
using fw::app::ParamRecordStatus;

enum class ParamFlashStatus : uint8_t {
  kOk = 0,
  kRecord,         // encode/decode refused the record: see record_status()
  kLocked,         // the unlock sequence did not unlock FLASH_CR
  kEraseFailed,    // an error flag or the erase did not finish in time
  kProgramFailed,  // an error flag or a word did not finish in time
  kVerifyFailed,   // read back differs from what was written
};

const char* to_string(ParamFlashStatus status);

class ParamFlash {
 public:
  static constexpr uint32_t kSectorAddress = 0x080E0000U;
  static constexpr uint32_t kSectorNumber = 11;
  static constexpr uint32_t kSectorBytes = 128U * 1024U;

  // Decodes the record at the sector's start against schema.
  ParamFlashStatus load(uint16_t schema, ParameterEntry* entries, size_t capacity, size_t* count);
  ParamFlashStatus save(uint16_t schema, const ParameterEntry* entries, size_t count);
  ParamRecordStatus record_status() const { return record_status_; }

 private:
  ParamRecordStatus record_status_ = ParamRecordStatus::kOk;
};

}  // namespace softjoint::board
