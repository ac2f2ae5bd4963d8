#pragma once
// Prescaler and period of an STM32 timer for an exact rate. Pure arithmetic (host-tested).

#include <cstdint>

namespace softjoint::board {

// clock_hz = rate_hz * prescaler * period exactly, prescaler (PSC + 1) in 1..65536 as small as possible (the
// finest period), period (ARR + 1) in 1..max_period. false when there is none.
struct TimerDivision {
  uint32_t prescaler = 1;
  uint32_t period = 1;
};
bool timer_division(uint32_t clock_hz, uint32_t rate_hz, uint32_t max_period, TimerDivision* division);

}  // namespace softjoint::board
