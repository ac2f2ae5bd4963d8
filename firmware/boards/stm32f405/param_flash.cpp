#include "param_flash.hpp"

#include <cstring>

#include "board.hpp"
#include "nvic.hpp"

namespace softjoint::board {
namespace {

constexpr uint32_t kFlash = 0x40023C00U;
constexpr uint32_t kAcr = kFlash + 0x00U;
constexpr uint32_t kKeyr = kFlash + 0x04U;
constexpr uint32_t kSr = kFlash + 0x0CU;
constexpr uint32_t kCr = kFlash + 0x10U;
constexpr uint32_t kKey1 = 0x45670123U;
constexpr uint32_t kKey2 = 0xCDEF89ABU;
constexpr uint32_t kSrErrors = (1U << 1) | (1U << 4) | (1U << 5) | (1U << 6) | (1U << 7);  // OPERR, WRP, PGA, PGP, PGS
constexpr uint32_t kSrEop = 1U << 0;
constexpr uint32_t kSrBsy = 1U << 16;
constexpr uint32_t kCrPg = 1U << 0;
constexpr uint32_t kCrSer = 1U << 1;
constexpr uint32_t kCrSnbShift = 3;
constexpr uint32_t kCrPsizeX32 = 2U << 8;
constexpr uint32_t kCrStrt = 1U << 16;
constexpr uint32_t kCrLock = 1U << 31;
constexpr uint32_t kAcrDcen = 1U << 10;
constexpr uint32_t kAcrDcrst = 1U << 12;

// Erase: 2 s maximum; one poll iteration from SRAM is a handful of cycles, so 168 M polls are more than 4 s.
constexpr uint32_t kErasePolls = 168'000'000U;
// One word: 16 us typical, 100 us maximum.
constexpr uint32_t kProgramPolls = 100'000U;

// Runs from SRAM (.data is copied there at reset): starts the prepared erase and waits for it, kicking the
// watchdog, without touching flash. Returns FLASH_SR. Self-contained: no calls into flash.
__attribute__((section(".data.ramfunc"), noinline, used)) uint32_t ram_erase_and_wait(uint32_t polls) {
  volatile uint32_t* const cr = reinterpret_cast<volatile uint32_t*>(kCr);
  volatile uint32_t* const sr = reinterpret_cast<volatile uint32_t*>(kSr);
  volatile uint32_t* const iwdg_kr = reinterpret_cast<volatile uint32_t*>(0x40003000U);
  *cr = *cr | kCrStrt;
  for (uint32_t i = 0; i < polls && (*sr & kSrBsy) != 0U; ++i) *iwdg_kr = 0xAAAAU;
  return *sr;
}

// Called through a pointer: SRAM is out of a direct bl's reach from flash.
uint32_t (*volatile g_ram_erase)(uint32_t) = ram_erase_and_wait;

bool wait_not_busy(uint32_t polls) {
  for (uint32_t i = 0; i < polls; ++i) {
    if ((reg(kSr) & kSrBsy) == 0U) return true;
  }
  return false;
}

bool unlock() {
  if ((reg(kCr) & kCrLock) == 0U) return true;
  reg(kKeyr) = kKey1;
  reg(kKeyr) = kKey2;
  return (reg(kCr) & kCrLock) == 0U;
}

void lock_and_flush_cache() {
  reg(kCr) = kCrLock;
  // The data cache may still hold the sector's old contents: reset it (only allowed while it is disabled).
  const uint32_t acr = reg(kAcr);
  reg(kAcr) = acr & ~kAcrDcen;
  reg(kAcr) = (acr & ~kAcrDcen) | kAcrDcrst;
  reg(kAcr) = acr & ~kAcrDcrst;
}

}  // namespace

const char* to_string(ParamFlashStatus status) {
  switch (status) {
    case ParamFlashStatus::kOk: return "ok";
    case ParamFlashStatus::kRecord: return "parameter record refused";
    case ParamFlashStatus::kLocked: return "flash did not unlock";
    case ParamFlashStatus::kEraseFailed: return "parameter sector erase failed";
    case ParamFlashStatus::kProgramFailed: return "parameter sector programming failed";
    case ParamFlashStatus::kVerifyFailed: return "parameter sector read-back differs";
  }
  return "unknown";
}

ParamFlashStatus ParamFlash::load(uint16_t schema, ParameterEntry* entries, size_t capacity, size_t* count) {
  const auto* sector = reinterpret_cast<const uint8_t*>(kSectorAddress);
  record_status_ = decode_param_record(sector, fw::app::kMaxParamRecordBytes, schema, entries, capacity, count);
  return record_status_ == ParamRecordStatus::kOk ? ParamFlashStatus::kOk : ParamFlashStatus::kRecord;
}

ParamFlashStatus ParamFlash::save(uint16_t schema, const ParameterEntry* entries, size_t count) {
  alignas(4) uint8_t record[fw::app::kMaxParamRecordBytes];
  size_t size = 0;
  record_status_ = encode_param_record(schema, entries, count, record, sizeof record, &size);
  if (record_status_ != ParamRecordStatus::kOk) return ParamFlashStatus::kRecord;

  if (!wait_not_busy(kProgramPolls) || !unlock()) return ParamFlashStatus::kLocked;
  reg(kSr) = kSrErrors | kSrEop;  // rc_w1: clear what an earlier operation left
  reg(kCr) = kCrPsizeX32 | kCrSer | (kSectorNumber << kCrSnbShift);
  const uint32_t primask = nvic::save_and_disable_interrupts();
  const uint32_t erase_sr = g_ram_erase(kErasePolls);
  nvic::restore_interrupts(primask);
  if ((erase_sr & (kSrBsy | kSrErrors)) != 0U) {
    lock_and_flush_cache();
    return ParamFlashStatus::kEraseFailed;
  }

  reg(kCr) = kCrPsizeX32 | kCrPg;
  volatile uint32_t* target = reinterpret_cast<volatile uint32_t*>(kSectorAddress);
  bool ok = true;
  for (size_t i = 0; i < (size + 3) / 4 && ok; ++i) {
    uint32_t word = 0xFFFFFFFFU;
    std::memcpy(&word, record + 4 * i, size - 4 * i >= 4 ? 4 : size - 4 * i);
    target[i] = word;
    ok = wait_not_busy(kProgramPolls) && (reg(kSr) & kSrErrors) == 0U;
  }
  lock_and_flush_cache();
  if (!ok) return ParamFlashStatus::kProgramFailed;
  if (std::memcmp(reinterpret_cast<const void*>(kSectorAddress), record, size) != 0)
    return ParamFlashStatus::kVerifyFailed;
  return ParamFlashStatus::kOk;
}

}  // namespace softjoint::board
