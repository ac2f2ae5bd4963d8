#pragma once
// Bit-level helpers the generated codec (messages.cpp) is built from. Signals are Intel (little-endian) with the
// DBC convention that a signal's start bit is its least significant bit in the 64-bit little-endian payload.
// Every helper is defined for every input: shifts stay below 64, signed values are formed without overflow.

#include <cmath>
#include <cstdint>
#include <cstring>

#include "softjoint/protocol/can_frame.hpp"
#include "softjoint/protocol/codec_status.hpp"

namespace softjoint::protocol::detail {

inline uint64_t load_payload(const CanFrame& frame) {
  uint64_t payload = 0;
  for (int i = 0; i < kMaxClassicCanPayload; ++i) {
    payload |= static_cast<uint64_t>(frame.data[i]) << (8 * i);
  }
  return payload;
}

inline void store_frame(uint32_t id, uint64_t payload, CanFrame* frame) {
  frame->id = id;
  frame->dlc = static_cast<uint8_t>(kMaxClassicCanPayload);
  for (int i = 0; i < kMaxClassicCanPayload; ++i) {
    frame->data[i] = static_cast<uint8_t>(payload >> (8 * i));
  }
}

constexpr uint64_t low_mask(unsigned bits) { return bits >= 64 ? ~uint64_t{0} : (uint64_t{1} << bits) - 1u; }

constexpr uint64_t get_bits(uint64_t payload, unsigned start, unsigned bits) {
  return (payload >> start) & low_mask(bits);
}

// Writes the low `bits` bits of raw (two's complement for negative values cast to uint64_t).
inline void put_bits(uint64_t* payload, unsigned start, unsigned bits, uint64_t raw) {
  const uint64_t mask = low_mask(bits) << start;
  *payload = (*payload & ~mask) | ((raw << start) & mask);
}

// Interprets the low `bits` bits (1..63) as two's complement.
constexpr int64_t sign_extend(uint64_t raw, unsigned bits) {
  const uint64_t sign = uint64_t{1} << (bits - 1u);
  return static_cast<int64_t>(raw ^ sign) - static_cast<int64_t>(sign);
}

inline uint32_t float_to_bits(float value) {
  uint32_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

inline float bits_to_float(uint32_t bits) {
  float value = 0.0f;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

// Physical value of a float32 signal: finite and inside [min, max].
inline EncodeStatus check_float(float value, float min, float max) {
  if (!std::isfinite(value)) return EncodeStatus::kNotANumber;
  if (value < min || value > max) return EncodeStatus::kOutOfRange;
  return EncodeStatus::kOk;
}

inline DecodeStatus check_decoded_float(float value, float min, float max) {
  if (!std::isfinite(value)) return DecodeStatus::kNotANumber;
  if (value < min || value > max) return DecodeStatus::kOutOfRange;
  return DecodeStatus::kOk;
}

inline float raw_to_scaled(int64_t raw, float factor, float offset) {
  return static_cast<float>(raw) * factor + offset;
}

// Physical -> raw for a scaled integer signal: raw = round((value - offset) / factor), computed in float (the
// firmware has a single-precision FPU) with 1 / factor precomputed. Accepted: [min, max] widened to what the
// decoder makes of raw_min and raw_max (raw_to_scaled in the same float arithmetic), so that every value a frame
// decodes to re-encodes, also at the rails (32767 * 0.001f is 32.7670021f, one float step above 32.767f). The
// clamp only absorbs float rounding at the range ends; values outside the range are refused before it.
inline EncodeStatus scale_to_raw(float value, float min, float max, float factor, float inv_factor, float offset,
                                 int64_t raw_min, int64_t raw_max, int64_t* raw) {
  if (!std::isfinite(value)) return EncodeStatus::kNotANumber;
  const float decoded_min = raw_to_scaled(raw_min, factor, offset);
  const float decoded_max = raw_to_scaled(raw_max, factor, offset);
  if (value < (decoded_min < min ? decoded_min : min) || value > (decoded_max > max ? decoded_max : max)) {
    return EncodeStatus::kOutOfRange;
  }
  int64_t r = static_cast<int64_t>(std::llround((value - offset) * inv_factor));
  if (r < raw_min) r = raw_min;
  if (r > raw_max) r = raw_max;
  *raw = r;
  return EncodeStatus::kOk;
}

}  // namespace softjoint::protocol::detail
