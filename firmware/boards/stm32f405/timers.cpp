#include "timers.hpp"

#include "board.hpp"
#include "nvic.hpp"
#include "rcc.hpp"

namespace softjoint::board {
namespace {

constexpr uint32_t kTim5 = 0x40000C00U;
constexpr uint32_t kTim7 = 0x40001400U;
constexpr uint32_t kCr1 = 0x00U;
constexpr uint32_t kDier = 0x0CU;
constexpr uint32_t kSr = 0x10U;
constexpr uint32_t kEgr = 0x14U;
constexpr uint32_t kCnt = 0x24U;
constexpr uint32_t kPsc = 0x28U;
constexpr uint32_t kArr = 0x2CU;
constexpr uint32_t kCr1Cen = 1U << 0;
constexpr uint32_t kCr1Urs = 1U << 2;  // only counter overflow raises the update interrupt, not UG
constexpr uint32_t kCr1Arpe = 1U << 7;

TickHandler g_tick_handler = nullptr;

}  // namespace

void MicrosecondClock::start() {
  rcc::enable(rcc::apb1enr(), rcc::kTim5En);
  reg(kTim5 + kCr1) = 0;
  reg(kTim5 + kPsc) = kApb1TimerClockHz / 1'000'000U - 1U;
  reg(kTim5 + kArr) = 0xFFFFFFFFU;
  reg(kTim5 + kEgr) = 1U;  // UG: load the prescaler now
  reg(kTim5 + kSr) = 0;
  reg(kTim5 + kCnt) = 0;
  reg(kTim5 + kCr1) = kCr1Cen;
  last_count_ = 0;
  high_ = 0;
}

uint64_t MicrosecondClock::now_us() const {
  // Called from the tick interrupt and from thread mode: the update of the extension must not be torn.
  const uint32_t primask = nvic::save_and_disable_interrupts();
  const uint32_t count = reg(kTim5 + kCnt);
  if (count < last_count_) high_ += 1ULL << 32;
  last_count_ = count;
  const uint64_t now = high_ | count;
  nvic::restore_interrupts(primask);
  return now;
}

bool tick_timer_start(uint32_t rate_hz, uint32_t priority, TickHandler handler) {
  TimerDivision division;
  if (handler == nullptr || !timer_division(kApb1TimerClockHz, rate_hz, 65536U, &division)) return false;
  rcc::enable(rcc::apb1enr(), rcc::kTim7En);
  g_tick_handler = handler;
  reg(kTim7 + kCr1) = kCr1Urs | kCr1Arpe;
  reg(kTim7 + kPsc) = division.prescaler - 1U;
  reg(kTim7 + kArr) = division.period - 1U;
  reg(kTim7 + kEgr) = 1U;
  reg(kTim7 + kSr) = 0;
  reg(kTim7 + kDier) = 1U;  // UIE
  nvic::set_priority(nvic::kTim7Irq, priority);
  nvic::enable(nvic::kTim7Irq);
  reg(kTim7 + kCr1) = kCr1Urs | kCr1Arpe | kCr1Cen;
  return true;
}

void tick_timer_stop() {
  reg(kTim7 + kCr1) = 0;
  nvic::disable(nvic::kTim7Irq);
}

}  // namespace softjoint::board

extern "C" void TIM7_IRQHandler() {
  // Clear first: the flag write takes a few bus cycles to reach the timer, and the handler must not re-enter.
  softjoint::board::reg(0x40001400U + 0x10U) = 0;
  if (softjoint::board::g_tick_handler != nullptr) softjoint::board::g_tick_handler();
}
