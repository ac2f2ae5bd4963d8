#include "iwdg_config.hpp"

namespace softjoint::board {
namespace {

constexpr uint32_t kMaxPrescalerCode = 6;
constexpr uint64_t kMaxCounts = 4096;  // RLR 0xFFF + 1

}  // namespace

const char* to_string(IwdgStatus status) {
  switch (status) {
    case IwdgStatus::kOk: return "ok";
    case IwdgStatus::kBadLsi: return "LSI frequency is 0 Hz";
    case IwdgStatus::kTooShort: return "timeout shorter than one watchdog count";
    case IwdgStatus::kTooLong: return "timeout longer than 4096 counts at /256";
  }
  return "unknown";
}

IwdgStatus compute_iwdg_settings(uint32_t timeout_us, uint32_t lsi_hz, IwdgSettings* settings) {
  if (lsi_hz == 0 || settings == nullptr) return IwdgStatus::kBadLsi;
  for (uint32_t code = 0; code <= kMaxPrescalerCode; ++code) {
    const uint64_t divider = 4ULL << code;
    const uint64_t denominator = 1'000'000ULL * divider;
    // counts = timeout_us * lsi / (1e6 * divider), to the nearest count.
    const uint64_t counts = (static_cast<uint64_t>(timeout_us) * lsi_hz + denominator / 2) / denominator;
    if (counts > kMaxCounts) continue;
    if (counts == 0) return IwdgStatus::kTooShort;
    settings->prescaler_code = code;
    settings->divider = static_cast<uint32_t>(divider);
    settings->reload = static_cast<uint32_t>(counts - 1);
    return IwdgStatus::kOk;
  }
  return IwdgStatus::kTooLong;
}

uint32_t iwdg_timeout_us(const IwdgSettings& settings, uint32_t lsi_hz) {
  if (lsi_hz == 0) return 0;
  const uint64_t counts = static_cast<uint64_t>(settings.reload) + 1;
  return static_cast<uint32_t>(counts * settings.divider * 1'000'000ULL / lsi_hz);
}

}  // namespace softjoint::board
