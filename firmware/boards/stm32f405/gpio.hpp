#pragma once
// GPIO configuration (RM0090 8.4): mode, output type, speed, pull, alternate function, per pin of pins.hpp.

#include <cstdint>

#include "pins.hpp"

namespace softjoint::board::gpio {

enum class Mode : uint32_t { kInput = 0, kOutput = 1, kAlternate = 2, kAnalog = 3 };
enum class Pull : uint32_t { kNone = 0, kUp = 1, kDown = 2 };

// Enables the port's clock and configures the pin. Outputs are push-pull; speed "high" (50 MHz class) for AF
// pins, "low" for plain outputs (less EMI on the valve driver lines).
void configure(const pins::Pin& pin, Mode mode, Pull pull = Pull::kNone);
// Sets an output's level before it is made an output, so it never glitches (BSRR).
void write(const pins::Pin& pin, bool high);
bool read(const pins::Pin& pin);

}  // namespace softjoint::board::gpio
