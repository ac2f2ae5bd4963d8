// MonotonicClock reads CLOCK_MONOTONIC; sleep_until_ns sleeps to an absolute deadline on it. These check what
// the functions return, never how fast they are.
#include "softjoint/hal/linux/monotonic_clock.hpp"

#include <gtest/gtest.h>

#include <ctime>

namespace softjoint::hal {
namespace {

int64_t raw_monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

TEST(HalMonotonicClock, ReadsClockMonotonicInNanoseconds) {
  MonotonicClock clock;
  const int64_t before = raw_monotonic_ns();
  const int64_t now = clock.now_ns();
  const int64_t after = raw_monotonic_ns();
  EXPECT_LE(before, now);
  EXPECT_LE(now, after);
}

TEST(HalMonotonicClock, NeverGoesBack) {
  MonotonicClock clock;
  int64_t last = clock.now_ns();
  for (int i = 0; i < 1000; ++i) {
    const int64_t t = clock.now_ns();
    ASSERT_GE(t, last);
    last = t;
  }
}

TEST(HalMonotonicClock, SleepUntilReturnsOnlyOnceTheDeadlinePassed) {
  MonotonicClock clock;
  const int64_t deadline = clock.now_ns() + 2000000;  // 2 ms
  EXPECT_TRUE(sleep_until_ns(deadline));
  EXPECT_GE(clock.now_ns(), deadline);
}

TEST(HalMonotonicClock, SleepUntilAPastDeadlineReturnsTrue) {
  MonotonicClock clock;
  const int64_t past = clock.now_ns() - 1000000000;
  EXPECT_TRUE(sleep_until_ns(past > 0 ? past : 0));
}

TEST(HalMonotonicClock, SleepUntilANegativeDeadlineIsRejected) { EXPECT_FALSE(sleep_until_ns(-1)); }

}  // namespace
}  // namespace softjoint::hal
