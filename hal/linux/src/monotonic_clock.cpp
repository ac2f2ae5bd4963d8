#include "softjoint/hal/linux/monotonic_clock.hpp"

#include <cerrno>
#include <ctime>

namespace softjoint::hal {

namespace {
constexpr int64_t kNsPerS = 1000000000;
}

int64_t MonotonicClock::now_ns() const {
  timespec ts{};
  // CLOCK_MONOTONIC cannot fail with a valid pointer, so there is no error path to report.
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

bool sleep_until_ns(int64_t deadline_ns) {
  if (deadline_ns < 0) return false;
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(deadline_ns % kNsPerS);
  int rc;
  // An absolute deadline makes restarting after EINTR exact: no remaining-time bookkeeping.
  while ((rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr)) == EINTR) {
  }
  return rc == 0;
}

}  // namespace softjoint::hal
