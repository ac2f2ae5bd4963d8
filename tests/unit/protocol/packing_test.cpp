// The bit helpers under the generated codec.
#include <gtest/gtest.h>

#include <cmath>

#include "softjoint/protocol/signal_packing.hpp"

namespace d = softjoint::protocol::detail;
namespace sp = softjoint::protocol;

TEST(ProtocolPacking, PayloadIsLittleEndian) {
  sp::CanFrame frame;
  d::store_frame(0x123, 0x0807060504030201ull, &frame);
  EXPECT_EQ(frame.id, 0x123u);
  EXPECT_EQ(frame.dlc, 8);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(frame.data[i], i + 1);
  EXPECT_EQ(d::load_payload(frame), 0x0807060504030201ull);
}

TEST(ProtocolPacking, BitsInsertAndExtract) {
  uint64_t p = ~uint64_t{0};
  d::put_bits(&p, 4, 8, 0x1A5);  // only the low 8 bits are written
  EXPECT_EQ(p, 0xFFFFFFFFFFFFFA5Full);
  EXPECT_EQ(d::get_bits(p, 4, 8), 0xA5u);
  d::put_bits(&p, 0, 64, 42);
  EXPECT_EQ(p, 42u);
  EXPECT_EQ(d::get_bits(p, 0, 64), 42u);
  d::put_bits(&p, 63, 1, 1);
  EXPECT_EQ(d::get_bits(p, 63, 1), 1u);
  d::put_bits(&p, 32, 32, static_cast<uint64_t>(int64_t{-2}));
  EXPECT_EQ(d::sign_extend(d::get_bits(p, 32, 32), 32), -2);
}

TEST(ProtocolPacking, SignExtend) {
  EXPECT_EQ(d::sign_extend(0xFF, 8), -1);
  EXPECT_EQ(d::sign_extend(0x7F, 8), 127);
  EXPECT_EQ(d::sign_extend(0x80, 8), -128);
  EXPECT_EQ(d::sign_extend(0x8000, 16), -32768);
  EXPECT_EQ(d::sign_extend(0x1, 1), -1);
}

TEST(ProtocolPacking, FloatBitsAreIeee) {
  EXPECT_EQ(d::float_to_bits(1.0f), 0x3F800000u);
  EXPECT_EQ(d::bits_to_float(0xC0000000u), -2.0f);
  EXPECT_TRUE(std::isnan(d::bits_to_float(0x7FC00000u)));
}

TEST(ProtocolPacking, ScaleToRawRoundsAndRefuses) {
  int64_t raw = 0;
  EXPECT_EQ(d::scale_to_raw(1.23456f, -3.0f, 3.0f, 1e-4f, 10000.0f, 0.0f, -30000, 30000, &raw), sp::EncodeStatus::kOk);
  EXPECT_EQ(raw, 12346);
  EXPECT_EQ(d::scale_to_raw(-1.23454f, -3.0f, 3.0f, 1e-4f, 10000.0f, 0.0f, -30000, 30000, &raw), sp::EncodeStatus::kOk);
  EXPECT_EQ(raw, -12345);
  EXPECT_EQ(d::scale_to_raw(5.0f, 0.0f, 10.0f, 1.0f, 1.0f, 2.0f, 0, 8, &raw), sp::EncodeStatus::kOk);
  EXPECT_EQ(raw, 3);  // offset subtracted
  EXPECT_EQ(d::scale_to_raw(3.01f, -3.0f, 3.0f, 1e-4f, 10000.0f, 0.0f, -30000, 30000, &raw), sp::EncodeStatus::kOutOfRange);
  EXPECT_EQ(d::scale_to_raw(NAN, -3.0f, 3.0f, 1e-4f, 10000.0f, 0.0f, -30000, 30000, &raw), sp::EncodeStatus::kNotANumber);
  // The clamp keeps a value at the range end inside the raw range even if float rounding overshoots.
  EXPECT_EQ(d::scale_to_raw(3.0f, -3.0f, 3.0f, 1e-4f, 10000.5f, 0.0f, -30000, 30000, &raw), sp::EncodeStatus::kOk);
  EXPECT_EQ(raw, 30000);
  // What the decoder makes of the raw ends is accepted, one float step beyond the spec's max included.
  const float rail = d::raw_to_scaled(32767, 0.001f, 0.0f);
  ASSERT_GT(rail, 32.767f);
  EXPECT_EQ(d::scale_to_raw(rail, -32.768f, 32.767f, 0.001f, 1000.0f, 0.0f, -32768, 32767, &raw), sp::EncodeStatus::kOk);
  EXPECT_EQ(raw, 32767);
  EXPECT_EQ(d::scale_to_raw(std::nextafter(rail, 40.0f), -32.768f, 32.767f, 0.001f, 1000.0f, 0.0f, -32768, 32767, &raw),
            sp::EncodeStatus::kOutOfRange);
  EXPECT_FLOAT_EQ(d::raw_to_scaled(-12345, 1e-4f, 0.0f), -1.2345f);
  EXPECT_FLOAT_EQ(d::raw_to_scaled(3, 1.0f, 2.0f), 5.0f);
}

TEST(ProtocolPacking, FloatChecks) {
  EXPECT_EQ(d::check_float(0.5f, -1.0f, 1.0f), sp::EncodeStatus::kOk);
  EXPECT_EQ(d::check_float(-1.5f, -1.0f, 1.0f), sp::EncodeStatus::kOutOfRange);
  EXPECT_EQ(d::check_float(INFINITY, -1.0f, 1.0f), sp::EncodeStatus::kNotANumber);
  EXPECT_EQ(d::check_decoded_float(NAN, -1.0f, 1.0f), sp::DecodeStatus::kNotANumber);
  EXPECT_EQ(d::check_decoded_float(1.5f, -1.0f, 1.0f), sp::DecodeStatus::kOutOfRange);
  EXPECT_EQ(d::check_decoded_float(1.0f, -1.0f, 1.0f), sp::DecodeStatus::kOk);
}
