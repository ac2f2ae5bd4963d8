#pragma once
// A monotonic time source. Code that needs "now" takes a Clock&, so tests can drive time by hand and the core
// never reads a clock itself. hal/linux's MonotonicClock reads CLOCK_MONOTONIC; a board reads its timer.

#include <cstdint>

namespace softjoint::hal {

class Clock {
 public:
  virtual ~Clock() = default;
  // Nanoseconds since an arbitrary fixed origin; never decreases.
  virtual int64_t now_ns() const = 0;
};

// A clock that moves only when told to: for tests of code that takes a Clock&.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(int64_t start_ns = 0) : now_ns_(start_ns) {}
  int64_t now_ns() const override { return now_ns_; }
  // Negative steps are ignored: a monotonic clock never goes back.
  void advance_ns(int64_t step_ns) {
    if (step_ns > 0) now_ns_ += step_ns;
  }

 private:
  int64_t now_ns_;
};

}  // namespace softjoint::hal
