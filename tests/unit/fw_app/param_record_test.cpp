#include "softjoint_fw/app/param_record.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace sb = softjoint::fw::app;

namespace {

const sb::ParameterEntry kEntries[2] = {{1, 3.0f}, {23, 100.0f}};

size_t encode(uint8_t* buffer, size_t capacity, uint16_t schema = 1) {
  size_t size = 0;
  EXPECT_EQ(sb::encode_param_record(schema, kEntries, 2, buffer, capacity, &size), sb::ParamRecordStatus::kOk);
  return size;
}

}  // namespace

TEST(FwParamRecord, Crc32CheckValue) {
  // The standard check value of CRC-32/ISO-HDLC over "123456789".
  const char* text = "123456789";
  EXPECT_EQ(sb::crc32_ieee(reinterpret_cast<const uint8_t*>(text), 9), 0xCBF43926u);
  // Incremental use gives the same result.
  const uint32_t first = sb::crc32_ieee(reinterpret_cast<const uint8_t*>(text), 4);
  EXPECT_EQ(sb::crc32_ieee(reinterpret_cast<const uint8_t*>(text) + 4, 5, first), 0xCBF43926u);
}

TEST(FwParamRecord, LayoutMatchesTheDocumentedFormat) {
  uint8_t buffer[sb::kMaxParamRecordBytes];
  ASSERT_EQ(encode(buffer, sizeof buffer), 32u);  // 12 header + 2 * 8 + 4
  EXPECT_EQ(std::memcmp(buffer, "SJPR", 4), 0);
  EXPECT_EQ(buffer[4], 1);   // schema
  EXPECT_EQ(buffer[8], 16);  // payload bytes
  EXPECT_EQ(buffer[12], 1);  // first id
  float value = 0.0f;
  std::memcpy(&value, buffer + 24, 4);
  EXPECT_EQ(value, 100.0f);
  // The CRC of this record computed independently (Python zlib.crc32 of the same 28 bytes).
  const uint32_t crc = static_cast<uint32_t>(buffer[28]) | (buffer[29] << 8) | (buffer[30] << 16) |
                       (static_cast<uint32_t>(buffer[31]) << 24);
  EXPECT_EQ(crc, 0x364F152Eu);
}

TEST(FwParamRecord, RoundTripInsideAnErasedSector) {
  uint8_t sector[512];
  std::memset(sector, 0xFF, sizeof sector);
  encode(sector, sizeof sector);
  sb::ParameterEntry out[sb::kMaxParamEntries];
  size_t count = 0;
  ASSERT_EQ(sb::decode_param_record(sector, sizeof sector, 1, out, sb::kMaxParamEntries, &count),
            sb::ParamRecordStatus::kOk);
  ASSERT_EQ(count, 2u);
  EXPECT_EQ(out[1].id, 23);
  EXPECT_EQ(out[1].value, 100.0f);
}

TEST(FwParamRecord, RefusesCorruptOldAndMissingRecords) {
  uint8_t buffer[64];
  sb::ParameterEntry out[sb::kMaxParamEntries];
  size_t count = 0;
  const size_t size = encode(buffer, sizeof buffer);
  // Every single-bit flip anywhere in the record is caught (by the CRC, or earlier by a header check).
  for (size_t bit = 0; bit < size * 8; ++bit) {
    uint8_t copy[64];
    std::memcpy(copy, buffer, sizeof copy);
    copy[bit / 8] = static_cast<uint8_t>(copy[bit / 8] ^ (1U << (bit % 8)));
    EXPECT_NE(sb::decode_param_record(copy, size, 1, out, sb::kMaxParamEntries, &count), sb::ParamRecordStatus::kOk)
        << bit;
  }
  EXPECT_EQ(sb::decode_param_record(buffer, size, 2, out, sb::kMaxParamEntries, &count),
            sb::ParamRecordStatus::kWrongSchema);
  uint8_t erased[64];
  std::memset(erased, 0xFF, sizeof erased);
  EXPECT_EQ(sb::decode_param_record(erased, sizeof erased, 1, out, sb::kMaxParamEntries, &count),
            sb::ParamRecordStatus::kErased);
  EXPECT_EQ(sb::decode_param_record(buffer, size - 1, 1, out, sb::kMaxParamEntries, &count),
            sb::ParamRecordStatus::kBadLength);
  EXPECT_EQ(sb::decode_param_record(buffer, size, 1, out, 1, &count), sb::ParamRecordStatus::kBufferTooSmall);
  buffer[0] = 0;
  EXPECT_EQ(sb::decode_param_record(buffer, size, 1, out, sb::kMaxParamEntries, &count),
            sb::ParamRecordStatus::kBadMagic);
}

TEST(FwParamRecord, EncodeRefusals) {
  uint8_t buffer[sb::kMaxParamRecordBytes];
  size_t size = 0;
  EXPECT_EQ(sb::encode_param_record(1, kEntries, 2, buffer, 31, &size), sb::ParamRecordStatus::kBufferTooSmall);
  const sb::ParameterEntry bad[1] = {{3, NAN}};
  EXPECT_EQ(sb::encode_param_record(1, bad, 1, buffer, sizeof buffer, &size), sb::ParamRecordStatus::kBadEntry);
  sb::ParameterEntry many[sb::kMaxParamEntries + 1];
  EXPECT_EQ(sb::encode_param_record(1, many, sb::kMaxParamEntries + 1, buffer, sizeof buffer, &size),
            sb::ParamRecordStatus::kTooManyEntries);
  EXPECT_EQ(sb::encode_param_record(1, nullptr, 0, buffer, sizeof buffer, &size), sb::ParamRecordStatus::kOk);
  EXPECT_EQ(size, 16u);
}

TEST(FwParamRecord, EveryStatusHasItsOwnReason) {
  const sb::ParamRecordStatus all[] = {
      sb::ParamRecordStatus::kOk,        sb::ParamRecordStatus::kErased,         sb::ParamRecordStatus::kBadMagic,
      sb::ParamRecordStatus::kWrongSchema, sb::ParamRecordStatus::kBadLength,    sb::ParamRecordStatus::kBadCrc,
      sb::ParamRecordStatus::kBufferTooSmall, sb::ParamRecordStatus::kTooManyEntries, sb::ParamRecordStatus::kBadEntry};
  for (size_t i = 0; i < sizeof all / sizeof all[0]; ++i) {
    EXPECT_STRNE(sb::to_string(all[i]), "unknown");
    for (size_t j = 0; j < i; ++j) EXPECT_STRNE(sb::to_string(all[i]), sb::to_string(all[j]));
  }
}
