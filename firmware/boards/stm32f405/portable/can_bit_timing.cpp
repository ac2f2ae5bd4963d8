#include "can_bit_timing.hpp"

#include "softjoint/protocol/protocol_constants.hpp"

namespace softjoint::board {
namespace {

constexpr uint32_t kMaxBitrate = 1'000'000;
constexpr uint32_t kMaxPrescaler = 1024;
constexpr uint32_t kMinTq = 8;   // below this the sample point cannot be placed usefully
constexpr uint32_t kMaxTq = 25;  // 1 + 16 + 8
constexpr uint32_t kMaxBs1 = 16;
constexpr uint32_t kMaxBs2 = 8;
constexpr uint32_t kMaxSjw = 4;

uint32_t distance(uint32_t a, uint32_t b) { return a > b ? a - b : b - a; }

uint16_t filter_half(uint32_t value11) { return static_cast<uint16_t>((value11 & hal::kMaxStandardCanId) << 5); }

constexpr uint16_t kRtrIdeBits = (1U << 4) | (1U << 3);

}  // namespace

const char* to_string(CanBitTimingStatus status) {
  switch (status) {
    case CanBitTimingStatus::kOk: return "ok";
    case CanBitTimingStatus::kBadClock: return "PCLK1 is 0 Hz";
    case CanBitTimingStatus::kBadBitrate: return "bitrate must be 1..1000000 bit/s";
    case CanBitTimingStatus::kBadSamplePoint: return "sample point must be 500..950 permille";
    case CanBitTimingStatus::kNoExactTiming: return "no prescaler gives a whole number of 8..25 quanta per bit";
  }
  return "unknown";
}

CanBitTimingStatus compute_can_bit_timing(uint32_t pclk_hz, uint32_t bitrate_bps, uint32_t target_permille,
                                          CanBitTiming* timing) {
  if (pclk_hz == 0) return CanBitTimingStatus::kBadClock;
  if (bitrate_bps == 0 || bitrate_bps > kMaxBitrate) return CanBitTimingStatus::kBadBitrate;
  if (target_permille < 500 || target_permille > 950) return CanBitTimingStatus::kBadSamplePoint;
  if (timing == nullptr) return CanBitTimingStatus::kBadClock;
  bool found = false;
  CanBitTiming best;
  uint32_t best_error = 0;
  for (uint32_t prescaler = 1; prescaler <= kMaxPrescaler; ++prescaler) {
    const uint64_t per_bit = static_cast<uint64_t>(prescaler) * bitrate_bps;
    if (pclk_hz % per_bit != 0) continue;
    const uint32_t tq = static_cast<uint32_t>(pclk_hz / per_bit);
    if (tq < kMinTq || tq > kMaxTq) continue;
    for (uint32_t bs2 = 1; bs2 <= kMaxBs2; ++bs2) {
      if (bs2 + 2 > tq) break;
      const uint32_t bs1 = tq - 1 - bs2;
      if (bs1 > kMaxBs1) continue;
      // |sample point - target| = error / (1000 tq); candidates are compared by cross-multiplying, exactly.
      const uint32_t error = distance(1000U * (1U + bs1), target_permille * tq);
      const uint32_t lhs = error * (found ? best.tq_per_bit : 1U);
      const uint32_t rhs = best_error * tq;
      if (!found || lhs < rhs || (lhs == rhs && tq > best.tq_per_bit)) {
        found = true;
        best_error = error;
        best.prescaler = prescaler;
        best.tq_per_bit = tq;
        best.bs1_tq = bs1;
        best.bs2_tq = bs2;
        best.sjw_tq = bs2 < kMaxSjw ? bs2 : kMaxSjw;
        best.sample_point_permille = 1000U * (1U + bs1) / tq;
      }
    }
  }
  if (!found) return CanBitTimingStatus::kNoExactTiming;
  *timing = best;
  return CanBitTimingStatus::kOk;
}

uint32_t can_btr_value(const CanBitTiming& timing) {
  return ((timing.sjw_tq - 1U) << 24) | ((timing.bs2_tq - 1U) << 20) | ((timing.bs1_tq - 1U) << 16) |
         (timing.prescaler - 1U);
}

size_t can_filter_banks(const hal::CanFilter* filters, size_t count, CanFilterBank* banks, size_t max_banks) {
  if (count == 0) return 0;
  if (filters == nullptr || banks == nullptr || count > 2 * max_banks) return SIZE_MAX;
  const size_t used = (count + 1) / 2;
  for (size_t bank = 0; bank < used; ++bank) {
    uint32_t slot[2];
    for (size_t k = 0; k < 2; ++k) {
      const size_t index = 2 * bank + k < count ? 2 * bank + k : 2 * bank;
      const uint32_t id16 = filter_half(filters[index].id);
      const uint32_t mask16 = static_cast<uint32_t>(filter_half(filters[index].mask) | kRtrIdeBits);
      slot[k] = (mask16 << 16) | id16;
    }
    banks[bank].fr1 = slot[0];
    banks[bank].fr2 = slot[1];
  }
  return used;
}

hal::CanFilter node_filter(uint8_t node) {
  hal::CanFilter filter;
  filter.id = static_cast<uint32_t>(node) << protocol::kCommandBits;
  filter.mask = hal::kMaxStandardCanId & ~((1U << protocol::kCommandBits) - 1U);
  return filter;
}

}  // namespace softjoint::board
