#pragma once
// DAC1/DAC2 (RM0090 14) on PA4/PA5: the command inputs of the two Enfield valve drivers, through the analog
// front end described by ValveDacParams (portable/valve_dac_map.hpp). No trigger (TEN = 0): a write to DHR12Rx
// reaches the pin one APB1 cycle later, so the tick's command is on the valve in the same tick.
//
// Safe state: the DACs are loaded with the vent code before they are enabled, and the drivers' enable line
// (VALVE_EN) goes high only after that. Until then, and after a reset, the drivers are disabled by their enable
// line's pull-down: a reset never leaves a valve filling.

#include <cstdint>

#include "valve_dac_map.hpp"

namespace softjoint::board {

class ValveDac {
 public:
  // Validates the mapping, configures the pins and the DACs, outputs vent on both and enables the drivers.
  ValveDacStatus open(const ValveDacParams& params);
  // u in [-1, 1] per valve (clamped; NaN vents). Ignored until open() succeeded.
  void write(const float command[2]);
  // Vent both, then disable the drivers (faults, shutdown).
  void disable();
  uint16_t last_code(int valve) const { return last_code_[valve & 1]; }

 private:
  ValveDacParams params_;
  bool open_ = false;
  uint16_t last_code_[2] = {0, 0};
};

}  // namespace softjoint::board
