#include "softjoint_fw/app/param_record.hpp"

#include <cmath>
#include <cstring>

namespace softjoint::fw::app {
namespace {

void put32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}

uint32_t get32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) | (static_cast<uint32_t>(p[2]) << 16) |
         (static_cast<uint32_t>(p[3]) << 24);
}

uint32_t float_bits(float value) {
  uint32_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

float bits_float(uint32_t bits) {
  float value = 0.0f;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

}  // namespace

uint32_t crc32_ieee(const uint8_t* data, size_t size, uint32_t crc) {
  crc = ~crc;
  for (size_t i = 0; i < size; ++i) {
    crc ^= data[i];
    for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0xEDB88320U & (0U - (crc & 1U)));
  }
  return ~crc;
}

const char* to_string(ParamRecordStatus status) {
  switch (status) {
    case ParamRecordStatus::kOk: return "ok";
    case ParamRecordStatus::kErased: return "no parameter record (erased sector)";
    case ParamRecordStatus::kBadMagic: return "no parameter record (bad magic)";
    case ParamRecordStatus::kWrongSchema: return "parameter record of another schema version";
    case ParamRecordStatus::kBadLength: return "parameter record length is invalid";
    case ParamRecordStatus::kBadCrc: return "parameter record CRC mismatch";
    case ParamRecordStatus::kBufferTooSmall: return "buffer too small for the parameter record";
    case ParamRecordStatus::kTooManyEntries: return "too many parameter entries";
    case ParamRecordStatus::kBadEntry: return "parameter entry is malformed or not finite";
  }
  return "unknown";
}

ParamRecordStatus encode_param_record(uint16_t schema, const ParameterEntry* entries, size_t count, uint8_t* out,
                                      size_t capacity, size_t* size) {
  if (count > kMaxParamEntries || (count > 0 && entries == nullptr)) return ParamRecordStatus::kTooManyEntries;
  const size_t payload = count * kParamEntryBytes;
  const size_t total = kParamRecordHeaderBytes + payload + 4;
  if (out == nullptr || size == nullptr || capacity < total) return ParamRecordStatus::kBufferTooSmall;
  for (size_t i = 0; i < count; ++i) {
    if (!std::isfinite(entries[i].value)) return ParamRecordStatus::kBadEntry;
  }
  put32(out, kParamRecordMagic);
  put32(out + 4, schema);
  put32(out + 8, static_cast<uint32_t>(payload));
  for (size_t i = 0; i < count; ++i) {
    uint8_t* entry = out + kParamRecordHeaderBytes + i * kParamEntryBytes;
    put32(entry, entries[i].id);
    put32(entry + 4, float_bits(entries[i].value));
  }
  put32(out + total - 4, crc32_ieee(out, total - 4));
  *size = total;
  return ParamRecordStatus::kOk;
}

ParamRecordStatus decode_param_record(const uint8_t* data, size_t size, uint16_t expected_schema,
                                      ParameterEntry* entries, size_t capacity, size_t* count) {
  if (data == nullptr || count == nullptr || size < kParamRecordHeaderBytes + 4)
    return ParamRecordStatus::kBadLength;
  const uint32_t magic = get32(data);
  if (magic == 0xFFFFFFFFU) return ParamRecordStatus::kErased;
  if (magic != kParamRecordMagic) return ParamRecordStatus::kBadMagic;
  const uint32_t length = get32(data + 8);
  if (length % kParamEntryBytes != 0 || length > kMaxPayloadBytes ||
      kParamRecordHeaderBytes + length + 4 > size)
    return ParamRecordStatus::kBadLength;
  const size_t body = kParamRecordHeaderBytes + length;
  // CRC before schema: a corrupt record is reported as corrupt, not as a version mismatch.
  if (crc32_ieee(data, body) != get32(data + body)) return ParamRecordStatus::kBadCrc;
  if (get32(data + 4) != expected_schema) return ParamRecordStatus::kWrongSchema;
  const size_t n = length / kParamEntryBytes;
  if (entries == nullptr || n > capacity) return ParamRecordStatus::kBufferTooSmall;
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* entry = data + kParamRecordHeaderBytes + i * kParamEntryBytes;
    const uint32_t id_word = get32(entry);
    const float value = bits_float(get32(entry + 4));
    if ((id_word >> 16) != 0 || !std::isfinite(value)) return ParamRecordStatus::kBadEntry;
    entries[i].id = static_cast<uint16_t>(id_word);
    entries[i].value = value;
  }
  *count = n;
  return ParamRecordStatus::kOk;
}

}  // namespace softjoint::fw::app
