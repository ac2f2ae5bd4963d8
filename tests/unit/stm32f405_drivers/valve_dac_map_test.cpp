#include "valve_dac_map.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace sb = softjoint::board;

TEST(Stm32ValveDac, DefaultMapsPlusMinusTenVoltDriver) {
  const sb::ValveDacParams p;
  ASSERT_EQ(sb::validate(p), sb::ValveDacStatus::kOk);
  EXPECT_EQ(sb::valve_dac_code(p, 1.0f), 4095);
  EXPECT_EQ(sb::valve_dac_code(p, -1.0f), 0);
  // u = 0.5: driver 5 V -> DAC (5 + 10) * 3.3 / 20 = 2.475 V -> 2.475 / 3.3 * 4095 = 3071.25.
  EXPECT_EQ(sb::valve_dac_code(p, 0.5f), 3071);
  // u = -0.5: driver -5 V -> 0.825 V -> 1023.75.
  EXPECT_EQ(sb::valve_dac_code(p, -0.5f), 1024);
  // u = 0: mid-scale, 2047.5 (either neighbour, float rounding decides).
  EXPECT_NEAR(sb::valve_dac_code(p, 0.0f), 2047.5, 0.5);
  EXPECT_NEAR(sb::valve_driver_volts(p, 0.25f), 2.5f, 1e-6f);
  EXPECT_NEAR(sb::dac_volts_for_driver(p, 5.0f), 2.475f, 1e-5f);
}

TEST(Stm32ValveDac, ClampsAndVentsOnNaN) {
  const sb::ValveDacParams p;
  EXPECT_EQ(sb::valve_dac_code(p, 3.0f), 4095);
  EXPECT_EQ(sb::valve_dac_code(p, -7.0f), 0);
  EXPECT_EQ(sb::valve_dac_code(p, NAN), 0);
  EXPECT_FLOAT_EQ(sb::valve_driver_volts(p, NAN), -10.0f);
  EXPECT_EQ(sb::dac_code_for_volts(p, -0.2f), 0);
  EXPECT_EQ(sb::dac_code_for_volts(p, 3.5f), 4095);
}

TEST(Stm32ValveDac, AsymmetricDriverAndOtherFrontEnd) {
  // 0..10 V driver with its null at 4 V, driven straight (gain 4, no offset) from a 2.5 V reference.
  sb::ValveDacParams p;
  p.driver_V_at_vent = 0.0f;
  p.driver_V_at_closed = 4.0f;
  p.driver_V_at_fill = 10.0f;
  p.frontend_gain = 4.0f;
  p.frontend_offset_V = 0.0f;
  p.dac_vref_V = 2.5f;
  ASSERT_EQ(sb::validate(p), sb::ValveDacStatus::kOk);
  EXPECT_EQ(sb::valve_dac_code(p, 0.0f), 1638);   // 4 V -> 1.0 V -> 1638.0
  EXPECT_EQ(sb::valve_dac_code(p, 0.25f), 2252);  // 5.5 V -> 1.375 V -> 2252.25
  EXPECT_EQ(sb::valve_dac_code(p, -0.5f), 819);   // 2 V -> 0.5 V -> 819.0
  EXPECT_EQ(sb::valve_dac_code(p, 1.0f), 4095);
  // Reversed polarity (a driver wired to vent on high voltage) is also monotonic and valid.
  std::swap(p.driver_V_at_vent, p.driver_V_at_fill);
  EXPECT_EQ(sb::validate(p), sb::ValveDacStatus::kOk);
  EXPECT_EQ(sb::valve_dac_code(p, -1.0f), 4095);
}

TEST(Stm32ValveDac, ValidationNamesTheProblem) {
  sb::ValveDacParams p;
  p.dac_vref_V = 5.0f;
  EXPECT_EQ(sb::validate(p), sb::ValveDacStatus::kBadVref);
  p = sb::ValveDacParams{};
  p.frontend_gain = 0.0f;
  EXPECT_EQ(sb::validate(p), sb::ValveDacStatus::kZeroGain);
  p = sb::ValveDacParams{};
  p.driver_V_at_closed = p.driver_V_at_vent;
  EXPECT_EQ(sb::validate(p), sb::ValveDacStatus::kNotMonotonic);
  p = sb::ValveDacParams{};
  p.driver_V_at_fill = 12.0f;  // needs 3.63 V from a 3.3 V DAC
  EXPECT_EQ(sb::validate(p), sb::ValveDacStatus::kOutOfDacRange);
  p = sb::ValveDacParams{};
  p.frontend_offset_V = NAN;
  EXPECT_EQ(sb::validate(p), sb::ValveDacStatus::kNotFinite);
  EXPECT_STRNE(sb::to_string(sb::ValveDacStatus::kOutOfDacRange), "unknown");
}
