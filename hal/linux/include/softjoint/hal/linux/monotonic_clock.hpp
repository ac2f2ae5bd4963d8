#pragma once
// CLOCK_MONOTONIC as a hal::Clock, and sleeping to absolute deadlines on it (what a periodic real-time loop
// needs: sleeping for relative intervals would let every cycle's lateness add up).

#include <cstdint>

#include "softjoint/hal/clock.hpp"

namespace softjoint::hal {

class MonotonicClock final : public Clock {
 public:
  int64_t now_ns() const override;
};

// Sleeps until CLOCK_MONOTONIC reaches deadline_ns (clock_nanosleep with TIMER_ABSTIME, resumed after
// signals). A deadline in the past returns at once. Returns false, without sleeping, for a negative deadline.
bool sleep_until_ns(int64_t deadline_ns);

}  // namespace softjoint::hal
