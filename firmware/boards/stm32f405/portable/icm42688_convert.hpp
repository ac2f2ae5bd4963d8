#pragma once
// TDK ICM-42688-P (6-axis IMU on SPI): register values, raw sample decoding and conversion to the link frame that
// core/estimation expects (estimation/imu_sample.hpp). Pure arithmetic (host-tested); the SPI transfers are in
// imu_spi.cpp. Register numbers and scales from the ICM-42688-P datasheet (DS-000347), user bank 0.

#include <cstdint>

#include "softjoint/estimation/imu_sample.hpp"

namespace softjoint::board::icm42688 {

// User bank 0 registers.
inline constexpr uint8_t kRegDeviceConfig = 0x11;  // bit 0 SOFT_RESET_CONFIG
inline constexpr uint8_t kRegIntConfig = 0x14;     // INT1 polarity / drive / mode
inline constexpr uint8_t kRegAccelDataX1 = 0x1F;   // first of 12 data bytes: accel X,Y,Z then gyro X,Y,Z, MSB first
inline constexpr uint8_t kRegIntStatus = 0x2D;
inline constexpr uint8_t kRegPwrMgmt0 = 0x4E;
inline constexpr uint8_t kRegGyroConfig0 = 0x4F;   // GYRO_FS_SEL [7:5], GYRO_ODR [3:0]
inline constexpr uint8_t kRegAccelConfig0 = 0x50;  // ACCEL_FS_SEL [7:5], ACCEL_ODR [3:0]
inline constexpr uint8_t kRegIntConfig1 = 0x64;    // bit 4 INT_ASYNC_RESET: must be cleared for INT1 to work
inline constexpr uint8_t kRegIntSource0 = 0x65;    // bit 3 UI_DRDY_INT1_EN
inline constexpr uint8_t kRegWhoAmI = 0x75;
inline constexpr uint8_t kRegBankSel = 0x76;
inline constexpr uint8_t kWhoAmIValue = 0x47;
inline constexpr uint8_t kSpiRead = 0x80;          // address MSB set: read
inline constexpr uint8_t kPwrMgmt0LowNoise = 0x0F; // GYRO_MODE = 11 and ACCEL_MODE = 11 (low-noise), temp on
inline constexpr uint8_t kIntConfigPushPullActiveHigh = 0x03;  // INT1 push-pull, active high, pulsed
inline constexpr uint8_t kIntConfig1Default = 0x00;  // INT_ASYNC_RESET cleared, default pulse timing (ODR <= 4 kHz)
inline constexpr uint8_t kIntSource0DataReady = 0x08;
inline constexpr uint8_t kIntStatusDataReady = 0x08;  // INT_STATUS bit 3 DATA_RDY_INT, cleared by reading it
inline constexpr int kBurstBytes = 12;
// A data register holds -32768 until the first sample after power-up or a mode change.
inline constexpr int16_t kInvalidSample = -32768;

enum class GyroRange : uint8_t { k2000dps = 0, k1000dps = 1, k500dps = 2, k250dps = 3 };  // GYRO_FS_SEL
enum class AccelRange : uint8_t { k16g = 0, k8g = 1, k4g = 2, k2g = 3 };                   // ACCEL_FS_SEL
// ODR codes (the same for accel and gyro).
enum class OutputRate : uint8_t { k8kHz = 3, k4kHz = 4, k2kHz = 5, k1kHz = 6, k200Hz = 7, k500Hz = 15 };

float gyro_lsb_per_dps(GyroRange range);  // 16.4 at 2000 dps, doubling per halving of the range
float accel_lsb_per_g(AccelRange range);  // 2048 at 16 g, doubling per halving of the range
uint8_t gyro_config0(GyroRange range, OutputRate rate);
uint8_t accel_config0(AccelRange range, OutputRate rate);

// Sensor axes, raw counts, in the IMU's own frame.
struct RawSample {
  int16_t accel[3] = {0, 0, 0};
  int16_t gyro[3] = {0, 0, 0};
};

// The 12 bytes read from ACCEL_DATA_X1 on (big-endian pairs).
RawSample parse_burst(const uint8_t bytes[kBurstBytes]);
// False when any axis still holds kInvalidSample.
bool is_valid(const RawSample& raw);

// How the IMU is mounted on the link: link axis i (x tangential, y radial outward, z the joint axis) is
// sign[i] * sensor axis axis[i]. A proper rotation: a permutation of 0,1,2 with signs whose determinant is +1
// (a mirrored mounting is a wiring mistake, not a valid board).
struct Mounting {
  uint8_t axis[3] = {0, 1, 2};
  int8_t sign[3] = {1, 1, 1};
};

struct Config {
  GyroRange gyro_range = GyroRange::k1000dps;   // the joint moves well below 1000 deg/s; resolution 1/32.8 deg/s
  AccelRange accel_range = AccelRange::k4g;     // gravity plus link acceleration, with margin
  OutputRate rate = OutputRate::k1kHz;          // one sample per inner tick
  Mounting mounting;
};

enum class ConfigStatus : uint8_t { kOk = 0, kBadRange, kBadRate, kBadAxes, kBadSigns, kMirrored };
const char* to_string(ConfigStatus status);
ConfigStatus validate(const Config& config);

// Raw counts -> SI in the link frame (m/s^2 with g = 9.80665, rad/s). config must have passed validate().
estimation::ImuSample to_link_sample(const RawSample& raw, const Config& config);

}  // namespace softjoint::board::icm42688
