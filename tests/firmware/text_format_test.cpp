// The allocation-free formatter that the firmware and the host self-check both print through.
#include "softjoint_fw/text_format.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>

namespace {

using namespace softjoint::fw;

std::string sci(double v, int digits = 9) {
  char buf[kNumberBufferSize];
  const std::size_t n = format_scientific(buf, sizeof buf, v, digits);
  EXPECT_EQ(n, std::string(buf).size());
  return buf;
}

TEST(TextFormat, UnsignedAndSignedIntegers) {
  char buf[kNumberBufferSize];
  EXPECT_EQ(format_uint(buf, sizeof buf, 0), 1U);
  EXPECT_STREQ(buf, "0");
  format_uint(buf, sizeof buf, std::numeric_limits<std::uint64_t>::max());
  EXPECT_STREQ(buf, "18446744073709551615");
  format_int(buf, sizeof buf, -42);
  EXPECT_STREQ(buf, "-42");
  format_int(buf, sizeof buf, std::numeric_limits<std::int64_t>::min());
  EXPECT_STREQ(buf, "-9223372036854775808");
  format_int(buf, sizeof buf, 1234567);
  EXPECT_STREQ(buf, "1234567");
}

TEST(TextFormat, HexHasEightDigits) {
  char buf[kNumberBufferSize];
  EXPECT_EQ(format_hex32(buf, sizeof buf, 0x2AU), 10U);
  EXPECT_STREQ(buf, "0x0000002a");
  format_hex32(buf, sizeof buf, 0xDEADBEEFU);
  EXPECT_STREQ(buf, "0xdeadbeef");
}

TEST(TextFormat, TruncatesInsteadOfOverflowing) {
  char buf[8];
  std::memset(buf, 'X', sizeof buf);
  const std::size_t n = format_int(buf, 5, -123456);
  EXPECT_EQ(n, 4U);
  EXPECT_STREQ(buf, "-123");
  EXPECT_EQ(buf[5], 'X');  // nothing written past the given size
  EXPECT_EQ(format_uint(buf, 0, 7), 0U);
}

TEST(TextFormat, ScientificExactValues) {
  EXPECT_EQ(sci(1.0), "1.00000000e+00");
  EXPECT_EQ(sci(-25.0), "-2.50000000e+01");
  EXPECT_EQ(sci(0.0), "0.00000000e+00");
  EXPECT_EQ(sci(-0.0), "-0.00000000e+00");
  EXPECT_EQ(sci(1e-300), "1.00000000e-300");
  EXPECT_EQ(sci(0.125, 3), "1.25e-01");
  EXPECT_EQ(sci(7.0, 1), "7e+00");
}

TEST(TextFormat, ScientificRoundsAndCarries) {
  EXPECT_EQ(sci(9.9999999999, 9), "1.00000000e+01");  // the carry adds a digit and bumps the exponent
  EXPECT_EQ(sci(1.23456789549, 9), "1.23456790e+00");
  EXPECT_EQ(sci(1.23456789449, 9), "1.23456789e+00");
}

TEST(TextFormat, ScientificSpecialValues) {
  EXPECT_EQ(sci(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(sci(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(sci(-std::numeric_limits<double>::infinity()), "-inf");
}

// Against the C library's correctly rounded %.8e over many magnitudes: the same number to within the rounding of
// the ninth digit (the scaling by ten in double costs at most a few 1e-15 relative).
TEST(TextFormat, ScientificAgreesWithPrintf) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> mantissa(1.0, 10.0);
  std::uniform_int_distribution<int> exponent(-40, 40);
  int identical = 0;
  const int kSamples = 2000;
  for (int i = 0; i < kSamples; ++i) {
    const double v = (i % 2 == 0 ? 1.0 : -1.0) * mantissa(rng) * std::pow(10.0, exponent(rng));
    char reference[64];
    std::snprintf(reference, sizeof reference, "%.8e", v);
    const std::string ours = sci(v);
    const double parsed = std::strtod(ours.c_str(), nullptr);
    EXPECT_NEAR(parsed, v, std::abs(v) * 5.1e-9) << ours << " vs " << reference;
    if (ours == reference) ++identical;
  }
  // Apart from values within 1e-15 of a rounding tie the strings are identical.
  EXPECT_GE(identical, kSamples - 5);
}

TEST(TextFormat, NineDigitsRoundTripFloats) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> dist(-1000.0f, 1000.0f);
  for (int i = 0; i < 1000; ++i) {
    const float v = dist(rng);
    const std::string text = sci(static_cast<double>(v));
    EXPECT_EQ(std::strtof(text.c_str(), nullptr), v) << text;
  }
}

}  // namespace
