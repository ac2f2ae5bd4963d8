#include "softjoint/joint/tick_clock.hpp"

#include <limits>

namespace softjoint::joint {
namespace {
constexpr uint32_t kStepBackFaultScore = 3;
constexpr uint32_t kJumpFaultCount = 10;
}  // namespace

// The times are whole microseconds, so gap <= max_step_s * 1e6 exactly when gap <= floor(max_step_s * 1e6):
// computed once per configuration, the 1 kHz tick does no double arithmetic (emulated on the Cortex-M4F).
void TickClock::set_max_step(float max_step_s) {
  const double v = static_cast<double>(max_step_s) * 1e6;
  if (!(v >= 0.0)) {
    max_gap_us_ = 0;  // NaN or negative: no gap (>= 1 us) is accepted
  } else if (v >= 1.8e19) {
    max_gap_us_ = std::numeric_limits<uint64_t>::max();
  } else {
    max_gap_us_ = static_cast<uint64_t>(v);
  }
}

TickTime TickClock::judge(uint64_t now_us, float first_dt_s) {
  TickTime t;
  if (!has_ticked_) {
    has_ticked_ = true;
    now_us_ = now_us;
    t.accepted = true;
    t.dt_s = first_dt_s;
    return t;
  }
  if (now_us > now_us_ && now_us - now_us_ <= max_gap_us_) {
    if (step_back_score_ > 0) --step_back_score_;
    consecutive_jumps_ = 0;
    t.accepted = true;
    t.dt_s = static_cast<float>(now_us - now_us_) * 1e-6f;
    now_us_ = now_us;
    return t;
  }
  ++refused_ticks_;
  if (now_us > now_us_) {
    now_us_ = now_us;  // a jump: time goes on from here (the gap is not integrated)
    if (consecutive_jumps_ < kJumpFaultCount) ++consecutive_jumps_;
    t.fault_persists = consecutive_jumps_ >= kJumpFaultCount;
  } else {
    step_back_score_ = step_back_score_ + 2 > 2 * kStepBackFaultScore ? 2 * kStepBackFaultScore : step_back_score_ + 2;
    t.fault_persists = step_back_score_ >= kStepBackFaultScore;
  }
  if (t.fault_persists) now_us_ = now_us;  // the clock as it is from now on
  return t;
}

}  // namespace softjoint::joint
