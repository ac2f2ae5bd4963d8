#include "icm42688_convert.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace icm = softjoint::board::icm42688;

TEST(Stm32Icm42688, ConfigRegisterValues) {
  // GYRO_FS_SEL = 1 (1000 dps) at [7:5], ODR 6 (1 kHz) at [3:0].
  EXPECT_EQ(icm::gyro_config0(icm::GyroRange::k1000dps, icm::OutputRate::k1kHz), 0x26);
  EXPECT_EQ(icm::accel_config0(icm::AccelRange::k4g, icm::OutputRate::k1kHz), 0x46);
  EXPECT_EQ(icm::gyro_config0(icm::GyroRange::k2000dps, icm::OutputRate::k500Hz), 0x0F);
  EXPECT_EQ(icm::accel_config0(icm::AccelRange::k2g, icm::OutputRate::k2kHz), 0x65);
  EXPECT_FLOAT_EQ(icm::gyro_lsb_per_dps(icm::GyroRange::k250dps), 131.0f);
  EXPECT_FLOAT_EQ(icm::accel_lsb_per_g(icm::AccelRange::k8g), 4096.0f);
}

TEST(Stm32Icm42688, BurstIsBigEndianAccelThenGyro) {
  const uint8_t bytes[12] = {0x12, 0x34, 0xFF, 0xFE, 0x80, 0x01, 0x00, 0x01, 0x7F, 0xFF, 0x01, 0x48};
  const icm::RawSample raw = icm::parse_burst(bytes);
  EXPECT_EQ(raw.accel[0], 0x1234);
  EXPECT_EQ(raw.accel[1], -2);
  EXPECT_EQ(raw.accel[2], -32767);
  EXPECT_EQ(raw.gyro[0], 1);
  EXPECT_EQ(raw.gyro[1], 32767);
  EXPECT_EQ(raw.gyro[2], 328);
  EXPECT_TRUE(icm::is_valid(raw));
  icm::RawSample reset = raw;
  reset.gyro[1] = icm::kInvalidSample;
  EXPECT_FALSE(icm::is_valid(reset));
}

TEST(Stm32Icm42688, ConvertsToTheLinkFrame) {
  // Mounted with the sensor's x along the link and its y against increasing theta: link x = -sensor y,
  // link y = sensor x, link z = sensor z (a rotation by 90 deg about z).
  icm::Config c;
  c.mounting.axis[0] = 1;
  c.mounting.axis[1] = 0;
  c.mounting.axis[2] = 2;
  c.mounting.sign[0] = -1;
  ASSERT_EQ(icm::validate(c), icm::ConfigStatus::kOk);
  icm::RawSample raw;
  raw.accel[0] = 8192;   // 1 g at +/-4 g along the sensor's x: gravity along the link (theta = 0, at rest)
  raw.accel[1] = -4096;  // 0.5 g
  raw.gyro[2] = 328;     // 10 deg/s at +/-1000 deg/s
  raw.gyro[0] = 1000;    // not the joint axis: ignored
  const auto s = icm::to_link_sample(raw, c);
  EXPECT_NEAR(s.accel_y_m_per_s2, 9.80665f, 1e-5f);
  EXPECT_NEAR(s.accel_x_m_per_s2, 0.5f * 9.80665f, 1e-5f);
  EXPECT_NEAR(s.gyro_z_rad_per_s, 10.0f * 3.14159265f / 180.0f, 1e-6f);
  // At rest the accelerometer's angle is atan2(-f_x, f_y): here -0.4636 rad.
  EXPECT_NEAR(softjoint::estimation::accel_angle_rad(s.accel_x_m_per_s2, s.accel_y_m_per_s2), -0.463648f, 1e-5f);
}

TEST(Stm32Icm42688, RefusesBadMountings) {
  icm::Config c;
  c.mounting.axis[1] = 0;
  EXPECT_EQ(icm::validate(c), icm::ConfigStatus::kBadAxes);
  c = icm::Config{};
  c.mounting.sign[2] = 0;
  EXPECT_EQ(icm::validate(c), icm::ConfigStatus::kBadSigns);
  c = icm::Config{};
  c.mounting.sign[2] = -1;  // one axis flipped: a mirror image
  EXPECT_EQ(icm::validate(c), icm::ConfigStatus::kMirrored);
  c.mounting.sign[1] = -1;  // two flipped: a 180 deg rotation about x
  EXPECT_EQ(icm::validate(c), icm::ConfigStatus::kOk);
  c = icm::Config{};
  c.mounting.axis[0] = 1;  // a swap alone is a reflection
  c.mounting.axis[1] = 0;
  EXPECT_EQ(icm::validate(c), icm::ConfigStatus::kMirrored);
  c = icm::Config{};
  c.rate = static_cast<icm::OutputRate>(12);
  EXPECT_EQ(icm::validate(c), icm::ConfigStatus::kBadRate);
  c = icm::Config{};
  c.gyro_range = static_cast<icm::GyroRange>(5);
  EXPECT_EQ(icm::validate(c), icm::ConfigStatus::kBadRange);
}

TEST(Stm32Icm42688, EveryStatusHasItsOwnReason) {
  const icm::ConfigStatus all[] = {icm::ConfigStatus::kOk,      icm::ConfigStatus::kBadRange,
                                   icm::ConfigStatus::kBadRate, icm::ConfigStatus::kBadAxes,
                                   icm::ConfigStatus::kBadSigns, icm::ConfigStatus::kMirrored};
  for (size_t i = 0; i < sizeof all / sizeof all[0]; ++i) {
    EXPECT_STRNE(icm::to_string(all[i]), "unknown");
    for (size_t j = 0; j < i; ++j) EXPECT_STRNE(icm::to_string(all[i]), icm::to_string(all[j]));
  }
}
