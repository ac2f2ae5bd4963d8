#include "timer_division.hpp"

#include <gtest/gtest.h>

namespace sb = softjoint::board;

TEST(Stm32TimerDivision, HandComputed) {
  sb::TimerDivision d;
  // 1 kHz from the 84 MHz APB1 timer clock: 84000 counts, too many for 16 bits, so /2 and 42000.
  ASSERT_TRUE(sb::timer_division(84'000'000, 1000, 65536, &d));
  EXPECT_EQ(d.prescaler, 2u);
  EXPECT_EQ(d.period, 42000u);
  // 8 kHz fits without a prescaler.
  ASSERT_TRUE(sb::timer_division(84'000'000, 8000, 65536, &d));
  EXPECT_EQ(d.prescaler, 1u);
  EXPECT_EQ(d.period, 10500u);
  // 7 Hz: 12e6 counts; no divisor of 12e6 lies in 184..191, the first that fits is 192 -> 62500.
  ASSERT_TRUE(sb::timer_division(84'000'000, 7, 65536, &d));
  EXPECT_EQ(d.prescaler, 192u);
  EXPECT_EQ(d.period, 62500u);
  // A 32-bit timer (TIM2/TIM5) takes the whole count.
  ASSERT_TRUE(sb::timer_division(84'000'000, 1, 0xFFFFFFFFu, &d));
  EXPECT_EQ(d.prescaler, 1u);
  EXPECT_EQ(d.period, 84'000'000u);
}

TEST(Stm32TimerDivision, RefusesInexactRates) {
  sb::TimerDivision d;
  EXPECT_FALSE(sb::timer_division(84'000'000, 11, 65536, &d));  // 84e6 / 11 is not whole
  EXPECT_FALSE(sb::timer_division(84'000'000, 0, 65536, &d));
  EXPECT_FALSE(sb::timer_division(84'000'000, 1000, 65536, nullptr));
}
