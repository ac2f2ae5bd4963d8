#pragma once
// The independent watchdog (RM0090 21), clocked by the LSI: once started it cannot be stopped, and it resets the
// chip unless kick() comes within the timeout. Settings from the timeout: portable/iwdg_config.hpp.

#include <cstdint>

#include "iwdg_config.hpp"

namespace softjoint::board::watchdog {

// Computes the settings for timeout_us against the nominal LSI, starts the IWDG (which also starts the LSI),
// loads them (bounded wait for PVU/RVU). kOk or the reason it did not start; *settings (may be null) gets them.
// At the LSI's extremes (17..47 kHz) the real timeout is iwdg_timeout_us(settings, kLsiMinHz / kLsiMaxHz): choose
// timeout_us so that even the shortest of them is above the longest gap between kicks.
IwdgStatus start(uint32_t timeout_us, IwdgSettings* settings);
inline void kick() { *reinterpret_cast<volatile uint32_t*>(0x40003000U) = 0xAAAAU; }

// True when the last reset came from the IWDG (RCC_CSR IWDGRSTF); clear_reset_flags() clears all reset flags.
bool last_reset_was_watchdog();
void clear_reset_flags();

}  // namespace softjoint::board::watchdog
