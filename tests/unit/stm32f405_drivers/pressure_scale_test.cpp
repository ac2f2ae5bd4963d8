#include "pressure_scale.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace sb = softjoint::board;

TEST(Stm32PressureScale, HandComputedPoints) {
  // 3.0 V reference, divider 1/2, 0.5 V at 0 kPa, 50 kPa/V: 2730 counts = 2/3 of full scale = 2.0 V at the ADC,
  // 4.0 V at the sensor, (4.0 - 0.5) * 50 = 175 kPa.
  sb::PressureSensorParams p;
  p.adc_vref_V = 3.0f;
  p.divider_gain = 0.5f;
  p.sensor_V_at_zero = 0.5f;
  p.span_kPa_per_V = 50.0f;
  p.valid_min_V = 0.25f;
  p.valid_max_V = 5.5f;
  ASSERT_EQ(sb::validate(p), sb::PressureSensorStatus::kOk);
  sb::PressureReading r = sb::pressure_from_counts(p, 2730.0f);
  EXPECT_NEAR(r.sensor_V, 4.0f, 1e-5f);
  EXPECT_NEAR(r.pressure_kPa, 175.0f, 1e-3f);
  EXPECT_TRUE(r.plausible);
  r = sb::pressure_from_counts(p, 1365.0f);  // 1.0 V -> 2.0 V -> 75 kPa
  EXPECT_NEAR(r.pressure_kPa, 75.0f, 1e-3f);
  r = sb::pressure_from_counts(p, 0.0f);  // a broken wire: 0 V is below the sensor's 0.25 V floor
  EXPECT_FALSE(r.plausible);
  EXPECT_NEAR(r.pressure_kPa, -25.0f, 1e-4f);
}

TEST(Stm32PressureScale, DefaultSensor) {
  const sb::PressureSensorParams p;
  ASSERT_EQ(sb::validate(p), sb::PressureSensorStatus::kOk);
  // 2048 counts: 1.650403 V at the ADC, 2.475604 V at the sensor, 1.975604 V * 51.7 kPa/V = 102.139 kPa.
  const sb::PressureReading r = sb::pressure_from_counts(p, 2048.0f);
  EXPECT_NEAR(r.sensor_V, 2.475604f, 1e-5f);
  EXPECT_NEAR(r.pressure_kPa, 102.1387f, 1e-3f);
  EXPECT_TRUE(r.plausible);
  EXPECT_FALSE(sb::pressure_from_counts(p, 4095.0f).plausible);  // 4.95 V: above the 4.75 V ceiling (a short)
}

TEST(Stm32PressureScale, MeanOfInterleavedScans) {
  const volatile uint16_t buffer[6] = {100, 200, 110, 210, 120, 221};
  EXPECT_FLOAT_EQ(sb::mean_channel_counts(buffer, 3, 2, 0), 110.0f);
  EXPECT_FLOAT_EQ(sb::mean_channel_counts(buffer, 3, 2, 1), 631.0f / 3.0f);
  EXPECT_FLOAT_EQ(sb::mean_channel_counts(buffer, 3, 2, 2), 0.0f);
  EXPECT_FLOAT_EQ(sb::mean_channel_counts(buffer, 0, 2, 0), 0.0f);
}

TEST(Stm32PressureScale, ValidationNamesTheProblem) {
  sb::PressureSensorParams p;
  p.divider_gain = 1.5f;
  EXPECT_EQ(sb::validate(p), sb::PressureSensorStatus::kBadDivider);
  p = sb::PressureSensorParams{};
  p.span_kPa_per_V = -1.0f;
  EXPECT_EQ(sb::validate(p), sb::PressureSensorStatus::kBadSpan);
  p = sb::PressureSensorParams{};
  p.valid_max_V = 5.0f;  // 5.0 * 2/3 = 3.33 V: beyond the 3.3 V ADC
  EXPECT_EQ(sb::validate(p), sb::PressureSensorStatus::kBadValidBand);
  p = sb::PressureSensorParams{};
  p.adc_vref_V = 1.0f;
  EXPECT_EQ(sb::validate(p), sb::PressureSensorStatus::kBadVref);
  p = sb::PressureSensorParams{};
  p.sensor_V_at_zero = INFINITY;
  EXPECT_EQ(sb::validate(p), sb::PressureSensorStatus::kNotFinite);
}

TEST(Stm32PressureScale, EveryStatusHasItsOwnReason) {
  const sb::PressureSensorStatus all[] = {sb::PressureSensorStatus::kOk,        sb::PressureSensorStatus::kNotFinite,
                                          sb::PressureSensorStatus::kBadVref,   sb::PressureSensorStatus::kBadDivider,
                                          sb::PressureSensorStatus::kBadSpan,   sb::PressureSensorStatus::kBadValidBand};
  for (size_t i = 0; i < sizeof all / sizeof all[0]; ++i) {
    EXPECT_STRNE(sb::to_string(all[i]), "unknown");
    for (size_t j = 0; j < i; ++j) EXPECT_STRNE(sb::to_string(all[i]), sb::to_string(all[j]));
  }
}
