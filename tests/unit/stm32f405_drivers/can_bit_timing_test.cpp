// Bit timings checked against values worked out by hand from RM0090 32.7.7 (tq = (BRP+1)/PCLK1, bit = 1 + BS1 +
// BS2 quanta, sample at the end of BS1), and the filter banks against the 16-bit mask layout of RM0090 32.7.4.
#include "can_bit_timing.hpp"

#include <gtest/gtest.h>

namespace sb = softjoint::board;

namespace {

sb::CanBitTiming timing_for(uint32_t bitrate) {
  sb::CanBitTiming t;
  EXPECT_EQ(sb::compute_can_bit_timing(42'000'000, bitrate, 875, &t), sb::CanBitTimingStatus::kOk) << bitrate;
  return t;
}

// What the bxCAN does with a 16-bit mask filter slot for a standard data frame (RTR = IDE = 0).
bool hardware_accepts(uint32_t slot, uint32_t id) {
  const uint32_t frame16 = (id & 0x7FFU) << 5;
  const uint32_t id16 = slot & 0xFFFFU;
  const uint32_t mask16 = slot >> 16;
  return ((frame16 ^ id16) & mask16) == 0;
}

}  // namespace

TEST(Stm32CanBitTiming, OneMbitAt42MHzIs14QuantaSampledAt857Permille) {
  // 42 MHz / 1 Mbit/s = 42 clocks per bit: 3 x 14 tq (sample 12/14), 6 x 7 (6/7, the same point with coarser
  // resynchronisation) and 2 x 21 (BS1 <= 16 caps it at 17/21) -- 14 quanta win.
  const sb::CanBitTiming t = timing_for(1'000'000);
  EXPECT_EQ(t.prescaler, 3u);
  EXPECT_EQ(t.tq_per_bit, 14u);
  EXPECT_EQ(t.bs1_tq, 11u);
  EXPECT_EQ(t.bs2_tq, 2u);
  EXPECT_EQ(t.sjw_tq, 2u);
  EXPECT_EQ(t.sample_point_permille, 857u);
  EXPECT_EQ(sb::can_btr_value(t), 0x011A0002u);  // SJW=1 [25:24], TS2=1 [22:20], TS1=10 [19:16], BRP=2
}

TEST(Stm32CanBitTiming, FiveHundredKbitAt42MHz) {
  const sb::CanBitTiming t = timing_for(500'000);
  EXPECT_EQ(t.prescaler, 6u);
  EXPECT_EQ(t.tq_per_bit, 14u);
  EXPECT_EQ(sb::can_btr_value(t), 0x011A0005u);
}

TEST(Stm32CanBitTiming, ExactSamplePointWinsWhenOneExists) {
  // 250 kbit/s: 168 clocks per bit = 21 x 8 tq, 1 + 6 + 1 -> exactly 87.5 %.
  const sb::CanBitTiming t = timing_for(250'000);
  EXPECT_EQ(t.prescaler, 21u);
  EXPECT_EQ(t.bs1_tq, 6u);
  EXPECT_EQ(t.bs2_tq, 1u);
  EXPECT_EQ(t.sjw_tq, 1u);
  EXPECT_EQ(t.sample_point_permille, 875u);
  EXPECT_EQ(sb::can_btr_value(t), 0x00050014u);
  // 125 kbit/s: 336 clocks = 21 x 16 or 42 x 8, both exact: the finer one (16 tq, 1 + 13 + 2).
  const sb::CanBitTiming s = timing_for(125'000);
  EXPECT_EQ(s.prescaler, 21u);
  EXPECT_EQ(s.tq_per_bit, 16u);
  EXPECT_EQ(s.bs1_tq, 13u);
  EXPECT_EQ(sb::can_btr_value(s), 0x011C0014u);
}

TEST(Stm32CanBitTiming, EveryResultGivesTheBitrateExactly) {
  for (uint32_t bitrate : {10'000u, 20'000u, 50'000u, 100'000u, 125'000u, 250'000u, 500'000u, 1'000'000u}) {
    const sb::CanBitTiming t = timing_for(bitrate);
    EXPECT_EQ(42'000'000u / (t.prescaler * t.tq_per_bit), bitrate);
    EXPECT_EQ(42'000'000u % (t.prescaler * t.tq_per_bit), 0u);
    EXPECT_EQ(t.tq_per_bit, 1 + t.bs1_tq + t.bs2_tq);
    EXPECT_LE(t.bs1_tq, 16u);
    EXPECT_LE(t.bs2_tq, 8u);
    EXPECT_LE(t.sjw_tq, t.bs2_tq);
  }
}

TEST(Stm32CanBitTiming, RefusesWhatCannotBeDone) {
  sb::CanBitTiming t;
  EXPECT_EQ(sb::compute_can_bit_timing(0, 500'000, 875, &t), sb::CanBitTimingStatus::kBadClock);
  EXPECT_EQ(sb::compute_can_bit_timing(42'000'000, 0, 875, &t), sb::CanBitTimingStatus::kBadBitrate);
  EXPECT_EQ(sb::compute_can_bit_timing(42'000'000, 2'000'000, 875, &t), sb::CanBitTimingStatus::kBadBitrate);
  EXPECT_EQ(sb::compute_can_bit_timing(42'000'000, 500'000, 400, &t), sb::CanBitTimingStatus::kBadSamplePoint);
  // 42e6 / 33e3 is not an integer: no prescaler gives an exact bitrate.
  EXPECT_EQ(sb::compute_can_bit_timing(42'000'000, 33'000, 875, &t), sb::CanBitTimingStatus::kNoExactTiming);
  EXPECT_STRNE(sb::to_string(sb::CanBitTimingStatus::kNoExactTiming), "unknown");
}

TEST(Stm32CanFilters, NodeFilterLayout) {
  const softjoint::hal::CanFilter f = sb::node_filter(3);
  EXPECT_EQ(f.id, 0x060u);
  EXPECT_EQ(f.mask, 0x7E0u);
  sb::CanFilterBank banks[2];
  ASSERT_EQ(sb::can_filter_banks(&f, 1, banks, 2), 1u);
  // STID 0x060 << 5 = 0x0C00; mask 0x7E0 << 5 = 0xFC00 plus RTR and IDE (0x18).
  EXPECT_EQ(banks[0].fr1, 0xFC180C00u);
  EXPECT_EQ(banks[0].fr2, 0xFC180C00u);
}

TEST(Stm32CanFilters, BanksAcceptExactlyWhatTheFiltersAccept) {
  const softjoint::hal::CanFilter filters[3] = {sb::node_filter(7), {0x123, 0x7FF}, {0x400, 0x700}};
  sb::CanFilterBank banks[sb::kCan1FilterBanks];
  ASSERT_EQ(sb::can_filter_banks(filters, 3, banks, sb::kCan1FilterBanks), 2u);
  EXPECT_EQ(banks[0].fr2, 0xFFF82460u);
  for (uint32_t id = 0; id <= 0x7FF; ++id) {
    bool expected = false;
    for (const auto& f : filters) expected = expected || softjoint::hal::can_filter_accepts(f, id);
    const bool got = hardware_accepts(banks[0].fr1, id) || hardware_accepts(banks[0].fr2, id) ||
                     hardware_accepts(banks[1].fr1, id) || hardware_accepts(banks[1].fr2, id);
    ASSERT_EQ(got, expected) << std::hex << id;
  }
}

TEST(Stm32CanFilters, CountLimits) {
  softjoint::hal::CanFilter filters[29];
  sb::CanFilterBank banks[sb::kCan1FilterBanks];
  EXPECT_EQ(sb::can_filter_banks(filters, 0, banks, sb::kCan1FilterBanks), 0u);
  EXPECT_EQ(sb::can_filter_banks(filters, 28, banks, sb::kCan1FilterBanks), 14u);
  EXPECT_EQ(sb::can_filter_banks(filters, 29, banks, sb::kCan1FilterBanks), SIZE_MAX);
  EXPECT_EQ(sb::can_filter_banks(nullptr, 1, banks, sb::kCan1FilterBanks), SIZE_MAX);
}
