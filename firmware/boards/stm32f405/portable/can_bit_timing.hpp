#pragma once
// bxCAN bit timing (RM0090 32.7.7, CAN_BTR) from the APB1 clock and a bitrate, and the acceptance filter bank
// values (RM0090 32.7.4) for the CanBus filter list. Pure arithmetic: compiles and is unit-tested on the host.
//
// One bit = SYNC_SEG (1 tq) + BS1 (1..16 tq) + BS2 (1..8 tq), tq = (BRP + 1) / PCLK1 with BRP 0..1023, and the
// bit is sampled at the end of BS1, so the sample point is (1 + BS1) / (1 + BS1 + BS2).

#include <cstddef>
#include <cstdint>

#include "softjoint/hal/can_bus.hpp"

namespace softjoint::board {

struct CanBitTiming {
  uint32_t prescaler = 0;   // BRP + 1: PCLK1 cycles per time quantum
  uint32_t tq_per_bit = 0;  // 1 + bs1_tq + bs2_tq
  uint32_t bs1_tq = 0;      // 1..16 (TS1 + 1)
  uint32_t bs2_tq = 0;      // 1..8 (TS2 + 1)
  uint32_t sjw_tq = 0;      // 1..4 (SJW + 1), never above bs2_tq
  uint32_t sample_point_permille = 0;  // 1000 * (1 + bs1_tq) / tq_per_bit, rounded down
};

enum class CanBitTimingStatus : uint8_t {
  kOk = 0,
  kBadClock,          // pclk_hz is 0
  kBadBitrate,        // 0 or above 1 Mbit/s (the ISO 11898 limit)
  kBadSamplePoint,    // target outside 50..95 %
  kNoExactTiming,     // no prescaler divides PCLK1 into a whole number (8..25) of quanta per bit
};

const char* to_string(CanBitTimingStatus status);

// The exact timing (no bitrate error) whose sample point is closest to target_permille; on a tie the one with more
// quanta per bit (finer resynchronisation). SJW is min(4, BS2): the largest resynchronisation jump the segments
// allow, for tolerance to oscillator mismatch between nodes.
CanBitTimingStatus compute_can_bit_timing(uint32_t pclk_hz, uint32_t bitrate_bps, uint32_t target_permille,
                                          CanBitTiming* timing);

// CAN_BTR: SJW[25:24], TS2[22:20], TS1[19:16], BRP[9:0] (loop-back and silent bits clear).
uint32_t can_btr_value(const CanBitTiming& timing);

// Filter banks in 16-bit identifier-mask mode: each bank's FxR1 and FxR2 hold one (id, mask) pair each, as
// mask[31:16] | id[15:0], with the 16-bit layout STID[10:0] at [15:5], RTR [4], IDE [3], EXID[17:15] [2:0].
// RTR and IDE are always compared (must be 0): only standard data frames pass.
struct CanFilterBank {
  uint32_t fr1 = 0;
  uint32_t fr2 = 0;
};

// CAN1 owns banks 0..13 (CAN2SB = 14, the reset value): up to 28 filters.
inline constexpr size_t kCan1FilterBanks = 14;

// The banks for count filters (a second slot with nothing to hold repeats the first). Returns the number of banks
// used, 0 for count == 0 (receive nothing); SIZE_MAX when filters is null with count > 0 or there are more
// filters than 2 * max_banks.
size_t can_filter_banks(const hal::CanFilter* filters, size_t count, CanFilterBank* banks, size_t max_banks);

// The filter that accepts every command of one node: id = node << 5 | command, so the top 6 bits must match.
// The protocol has no broadcast ids (protocol/softjoint.json): this one filter is all a joint needs.
hal::CanFilter node_filter(uint8_t node);

}  // namespace softjoint::board
