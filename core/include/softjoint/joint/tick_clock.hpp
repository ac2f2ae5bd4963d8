#pragma once
// The controller's view of time: which tick times it accepts, the step dt between accepted ticks, and when a
// clock that runs wrong becomes a fault. The controller reads no clock; every tick brings its time in whole
// microseconds and this class judges it once, so the filter, the plant monitor and the pressure loops of one
// tick integrate over the same dt.
//
// A tick is refused when its time is not after the last accepted tick's (a clock step back, or the same time
// twice) or more than max_step_s after it (a jump: the filter would refuse that step, the PID would integrate
// over it). After a jump time goes on from the refused tick; after a step back the last good time stays.
// The clock fault persists when two ticks among three step back (score +2 per step back, -1 per accepted tick,
// fault at 3) or ten ticks in a row jump (one jump is a late tick of a stalled loop, as an emulated board has
// often); time is then taken as it is from the refused tick on.

#include <cstdint>

namespace softjoint::joint {

struct TickTime {
  bool accepted = false;
  float dt_s = 0.0f;           // accepted: seconds since the last accepted tick (the first tick: first_dt_s)
  bool fault_persists = false;  // refused: the clock fault must latch now
};

class TickClock {
 public:
  // max_step_s: the longest accepted step (NaN or negative: none is accepted after the first tick).
  explicit TickClock(float max_step_s) { set_max_step(max_step_s); }
  void set_max_step(float max_step_s);

  // Judges the time of one tick; first_dt_s is the step the very first tick reports.
  TickTime judge(uint64_t now_us, float first_dt_s);

  // The time the controller is at: the last accepted tick's (or a refused one's that time goes on from).
  uint64_t now_us() const { return now_us_; }
  // A tick was refused recently: arming and fault resets wait until accepted ticks have cleared it.
  bool recently_refused() const { return step_back_score_ > 0 || consecutive_jumps_ > 0; }
  uint32_t refused_ticks() const { return refused_ticks_; }

 private:
  uint64_t max_gap_us_ = 0;
  uint64_t now_us_ = 0;
  bool has_ticked_ = false;
  uint32_t step_back_score_ = 0;
  uint32_t consecutive_jumps_ = 0;
  uint32_t refused_ticks_ = 0;
};

}  // namespace softjoint::joint
