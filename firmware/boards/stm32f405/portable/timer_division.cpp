#include "timer_division.hpp"

namespace softjoint::board {

bool timer_division(uint32_t clock_hz, uint32_t rate_hz, uint32_t max_period, TimerDivision* division) {
  if (rate_hz == 0 || division == nullptr || clock_hz % rate_hz != 0) return false;
  const uint32_t total = clock_hz / rate_hz;
  for (uint32_t prescaler = 1; prescaler <= 65536U; ++prescaler) {
    if (total % prescaler != 0) continue;
    const uint32_t period = total / prescaler;
    if (period <= max_period) {
      division->prescaler = prescaler;
      division->period = period;
      return true;
    }
  }
  return false;
}

}  // namespace softjoint::board
