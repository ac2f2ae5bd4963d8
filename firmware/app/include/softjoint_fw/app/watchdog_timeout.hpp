#pragma once
// The watchdog timeout of every board, one number: the stm32f405's IWDG (against its 32 kHz LSI) and the
// mps2_an386's CMSDK APB watchdog (25 MHz) are both set from it.
//
// JointApp::inner_tick() kicks the watchdog at its end, every 1 ms: 50 ms is many lost ticks, not one late tick
// (>= 34 ms even at the fastest LSI, 47 kHz, where the IWDG counts fastest).

#include <cstdint>

namespace softjoint::fw::app {

inline constexpr uint32_t kWatchdogTimeout_us = 50'000;

}  // namespace softjoint::fw::app
