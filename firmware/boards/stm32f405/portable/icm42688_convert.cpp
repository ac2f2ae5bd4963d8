#include "icm42688_convert.hpp"

namespace softjoint::board::icm42688 {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kRadPerDeg = kPi / 180.0f;

bool known_rate(OutputRate rate) {
  switch (rate) {
    case OutputRate::k8kHz:
    case OutputRate::k4kHz:
    case OutputRate::k2kHz:
    case OutputRate::k1kHz:
    case OutputRate::k200Hz:
    case OutputRate::k500Hz: return true;
  }
  return false;
}

int16_t be16(const uint8_t* p) { return static_cast<int16_t>(static_cast<uint16_t>((p[0] << 8) | p[1])); }

}  // namespace

float gyro_lsb_per_dps(GyroRange range) {
  // 32768 counts over the full scale: 2000 dps -> 16.384, which the datasheet rounds to 16.4.
  switch (range) {
    case GyroRange::k2000dps: return 16.4f;
    case GyroRange::k1000dps: return 32.8f;
    case GyroRange::k500dps: return 65.5f;
    case GyroRange::k250dps: return 131.0f;
  }
  return 16.4f;
}

float accel_lsb_per_g(AccelRange range) {
  switch (range) {
    case AccelRange::k16g: return 2048.0f;
    case AccelRange::k8g: return 4096.0f;
    case AccelRange::k4g: return 8192.0f;
    case AccelRange::k2g: return 16384.0f;
  }
  return 2048.0f;
}

uint8_t gyro_config0(GyroRange range, OutputRate rate) {
  return static_cast<uint8_t>((static_cast<uint8_t>(range) << 5) | (static_cast<uint8_t>(rate) & 0x0F));
}

uint8_t accel_config0(AccelRange range, OutputRate rate) {
  return static_cast<uint8_t>((static_cast<uint8_t>(range) << 5) | (static_cast<uint8_t>(rate) & 0x0F));
}

RawSample parse_burst(const uint8_t bytes[kBurstBytes]) {
  RawSample raw;
  for (int i = 0; i < 3; ++i) {
    raw.accel[i] = be16(bytes + 2 * i);
    raw.gyro[i] = be16(bytes + 6 + 2 * i);
  }
  return raw;
}

bool is_valid(const RawSample& raw) {
  for (int i = 0; i < 3; ++i) {
    if (raw.accel[i] == kInvalidSample || raw.gyro[i] == kInvalidSample) return false;
  }
  return true;
}

const char* to_string(ConfigStatus status) {
  switch (status) {
    case ConfigStatus::kOk: return "ok";
    case ConfigStatus::kBadRange: return "unknown gyro or accel range";
    case ConfigStatus::kBadRate: return "unknown output data rate";
    case ConfigStatus::kBadAxes: return "mounting axes must be a permutation of 0, 1, 2";
    case ConfigStatus::kBadSigns: return "mounting signs must be +1 or -1";
    case ConfigStatus::kMirrored: return "mounting is a reflection (determinant -1), not a rotation";
  }
  return "unknown";
}

ConfigStatus validate(const Config& c) {
  if (static_cast<uint8_t>(c.gyro_range) > 3 || static_cast<uint8_t>(c.accel_range) > 3)
    return ConfigStatus::kBadRange;
  if (!known_rate(c.rate)) return ConfigStatus::kBadRate;
  bool seen[3] = {false, false, false};
  for (int i = 0; i < 3; ++i) {
    if (c.mounting.axis[i] > 2 || seen[c.mounting.axis[i]]) return ConfigStatus::kBadAxes;
    seen[c.mounting.axis[i]] = true;
    if (c.mounting.sign[i] != 1 && c.mounting.sign[i] != -1) return ConfigStatus::kBadSigns;
  }
  // Determinant of a signed permutation matrix: the product of the signs times the permutation's parity.
  int inversions = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      if (c.mounting.axis[i] > c.mounting.axis[j]) ++inversions;
    }
  }
  const int det = (inversions % 2 == 0 ? 1 : -1) * c.mounting.sign[0] * c.mounting.sign[1] * c.mounting.sign[2];
  if (det != 1) return ConfigStatus::kMirrored;
  return ConfigStatus::kOk;
}

estimation::ImuSample to_link_sample(const RawSample& raw, const Config& c) {
  const float accel_scale = estimation::kGravity_m_per_s2 / accel_lsb_per_g(c.accel_range);
  const float gyro_scale = kRadPerDeg / gyro_lsb_per_dps(c.gyro_range);
  float accel[3];
  float gyro[3];
  for (int i = 0; i < 3; ++i) {
    const int axis = c.mounting.axis[i];
    const float sign = static_cast<float>(c.mounting.sign[i]);
    accel[i] = sign * static_cast<float>(raw.accel[axis]) * accel_scale;
    gyro[i] = sign * static_cast<float>(raw.gyro[axis]) * gyro_scale;
  }
  estimation::ImuSample sample;
  sample.accel_x_m_per_s2 = accel[0];
  sample.accel_y_m_per_s2 = accel[1];
  sample.gyro_z_rad_per_s = gyro[2];
  return sample;
}

}  // namespace softjoint::board::icm42688
