#include "watchdog.hpp"

#include "board.hpp"
#include "rcc.hpp"

namespace softjoint::board::watchdog {
namespace {

constexpr uint32_t kIwdg = 0x40003000U;
constexpr uint32_t kKr = 0x00U;
constexpr uint32_t kPr = 0x04U;
constexpr uint32_t kRlr = 0x08U;
constexpr uint32_t kSr = 0x0CU;
constexpr uint32_t kKeyStart = 0xCCCCU;
constexpr uint32_t kKeyUnlock = 0x5555U;
constexpr uint32_t kKeyReload = 0xAAAAU;
constexpr uint32_t kSrBusy = 0x3U;  // PVU | RVU: the LSI domain has not taken the new values yet
// An update crosses into the LSI domain in up to 5 LSI cycles (~300 us at 17 kHz) -- at 168 MHz far fewer polls.
constexpr uint32_t kPolls = 1'000'000;

}  // namespace

IwdgStatus start(uint32_t timeout_us, IwdgSettings* out) {
  IwdgSettings settings;
  const IwdgStatus status = compute_iwdg_settings(timeout_us, kLsiNominalHz, &settings);
  if (status != IwdgStatus::kOk) return status;
  reg(kIwdg + kKr) = kKeyStart;
  reg(kIwdg + kKr) = kKeyUnlock;
  reg(kIwdg + kPr) = settings.prescaler_code;
  reg(kIwdg + kRlr) = settings.reload;
  for (uint32_t i = 0; i < kPolls && (reg(kIwdg + kSr) & kSrBusy) != 0U; ++i) {
  }
  reg(kIwdg + kKr) = kKeyReload;
  if (out != nullptr) *out = settings;
  return IwdgStatus::kOk;
}

bool last_reset_was_watchdog() { return (rcc::csr() & rcc::kCsrIwdgReset) != 0U; }
void clear_reset_flags() { rcc::csr() = rcc::csr() | rcc::kCsrRemoveFlags; }

}  // namespace softjoint::board::watchdog
