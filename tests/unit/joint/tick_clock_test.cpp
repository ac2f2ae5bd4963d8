#include "softjoint/joint/tick_clock.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace softjoint::joint {
namespace {

TEST(TickClock, FirstTickIsAcceptedWithTheGivenStep) {
  TickClock clock(0.05f);
  const TickTime t = clock.judge(123456, 0.001f);
  EXPECT_TRUE(t.accepted);
  EXPECT_FLOAT_EQ(t.dt_s, 0.001f);
  EXPECT_EQ(clock.now_us(), 123456u);
  EXPECT_FALSE(clock.recently_refused());
}

TEST(TickClock, AcceptedStepIsTheDifferenceInSeconds) {
  TickClock clock(0.05f);
  clock.judge(1000, 0.001f);
  const TickTime t = clock.judge(3500, 0.001f);
  EXPECT_TRUE(t.accepted);
  EXPECT_FLOAT_EQ(t.dt_s, 0.0025f);
  EXPECT_EQ(clock.now_us(), 3500u);
  EXPECT_EQ(clock.refused_ticks(), 0u);
}

TEST(TickClock, TheLongestStepIsAcceptedAndOneMicrosecondMoreIsAJump) {
  TickClock clock(0.015625f);  // exact in binary: 15625 us
  clock.judge(0, 0.001f);
  EXPECT_TRUE(clock.judge(15625, 0.001f).accepted);
  const TickTime jump = clock.judge(31251, 0.001f);
  EXPECT_FALSE(jump.accepted);
  EXPECT_FALSE(jump.fault_persists);
  EXPECT_EQ(clock.now_us(), 31251u);  // time goes on from a jump
  EXPECT_TRUE(clock.recently_refused());
  EXPECT_TRUE(clock.judge(32251, 0.001f).accepted);
  EXPECT_FALSE(clock.recently_refused());  // one accepted tick clears a jump
}

TEST(TickClock, AStepBackKeepsTheLastGoodTime) {
  TickClock clock(0.05f);
  clock.judge(5000, 0.001f);
  const TickTime back = clock.judge(4000, 0.001f);
  EXPECT_FALSE(back.accepted);
  EXPECT_FALSE(back.fault_persists);
  EXPECT_EQ(clock.now_us(), 5000u);
  EXPECT_FALSE(clock.judge(5000, 0.001f).accepted);  // the same time twice is refused too
  EXPECT_EQ(clock.refused_ticks(), 2u);
}

TEST(TickClock, TwoStepsBackAmongThreeTicksPersist) {
  TickClock clock(0.05f);
  clock.judge(10000, 0.001f);
  EXPECT_FALSE(clock.judge(9000, 0.001f).fault_persists);  // score 2
  EXPECT_TRUE(clock.judge(11000, 0.001f).accepted);        // score 1
  const TickTime second = clock.judge(10500, 0.001f);      // score 3
  EXPECT_TRUE(second.fault_persists);
  EXPECT_EQ(clock.now_us(), 10500u);  // the clock is taken as it is from now on
  // Three accepted ticks bring the score back to zero.
  EXPECT_TRUE(clock.judge(11500, 0.001f).accepted);
  EXPECT_TRUE(clock.judge(12500, 0.001f).accepted);
  EXPECT_TRUE(clock.recently_refused());
  EXPECT_TRUE(clock.judge(13500, 0.001f).accepted);
  EXPECT_FALSE(clock.recently_refused());
}

TEST(TickClock, StepsBackFarApartDoNotPersist) {
  TickClock clock(0.05f);
  uint64_t t = 10000;
  clock.judge(t, 0.001f);
  for (int round = 0; round < 5; ++round) {
    EXPECT_FALSE(clock.judge(t - 500, 0.001f).fault_persists);
    for (int i = 0; i < 2; ++i) EXPECT_TRUE(clock.judge(t += 1000, 0.001f).accepted);
  }
}

TEST(TickClock, TenJumpsInARowPersist) {
  TickClock clock(0.01f);
  uint64_t t = 0;
  clock.judge(t, 0.001f);
  for (int i = 1; i < 10; ++i) EXPECT_FALSE(clock.judge(t += 20000, 0.001f).fault_persists) << i;
  EXPECT_TRUE(clock.judge(t += 20000, 0.001f).fault_persists);
  EXPECT_EQ(clock.refused_ticks(), 10u);
}

TEST(TickClock, WithoutAValidLongestStepOnlyTheFirstTickIsAccepted) {
  TickClock clock(std::nanf(""));
  EXPECT_TRUE(clock.judge(1000, 0.001f).accepted);
  EXPECT_FALSE(clock.judge(1001, 0.001f).accepted);
  clock.set_max_step(-1.0f);
  EXPECT_FALSE(clock.judge(1002, 0.001f).accepted);
  clock.set_max_step(0.001f);
  EXPECT_TRUE(clock.judge(2002, 0.001f).accepted);
  clock.set_max_step(1e30f);  // beyond any uint64 microsecond count: every forward step
  EXPECT_TRUE(clock.judge(2002 + 1000000000000ull, 0.001f).accepted);
}

}  // namespace
}  // namespace softjoint::joint
