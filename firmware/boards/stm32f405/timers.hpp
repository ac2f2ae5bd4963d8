#pragma once
// Time base of the board: TIM5 (32-bit) free running at 1 MHz is the microsecond clock (hal::Clock and the
// application's now_us), TIM7 (basic timer) interrupts at the inner tick rate (1 kHz). Both count the APB1 timer
// clock, 84 MHz (2 x PCLK1, RM0090 6.2: APB1 prescaler != 1). Registers: RM0090 18.4 (TIM2-5), 20.4 (TIM6/7).

#include <cstdint>

#include "softjoint/hal/clock.hpp"
#include "timer_division.hpp"

namespace softjoint::board {

inline constexpr uint32_t kApb1TimerClockHz = 84'000'000;

// TIM5 at 1 MHz; now_us() extends its 32-bit count to 64 bits (it must be read at least once per 71 minutes:
// the inner tick does, every millisecond).
class MicrosecondClock final : public hal::Clock {
 public:
  // A static object, never deleted. hal's interfaces have virtual destructors, so the compiler emits a deleting
  // destructor; this class operator delete keeps it off the global one (and with it malloc/free).
  static void operator delete(void*) { __builtin_trap(); }
  void start();
  uint64_t now_us() const;
  int64_t now_ns() const override { return static_cast<int64_t>(now_us() * 1000U); }

 private:
  mutable uint32_t last_count_ = 0;
  mutable uint64_t high_ = 0;  // wraps counted, << 32
};

// TIM7 update interrupt at rate_hz (TIM7_IRQHandler calls the handler). false if the rate cannot be made exactly.
using TickHandler = void (*)();
bool tick_timer_start(uint32_t rate_hz, uint32_t priority, TickHandler handler);
void tick_timer_stop();

}  // namespace softjoint::board
