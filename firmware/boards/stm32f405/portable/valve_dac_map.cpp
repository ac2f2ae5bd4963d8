#include "valve_dac_map.hpp"

#include <cmath>

namespace softjoint::board {

const char* to_string(ValveDacStatus status) {
  switch (status) {
    case ValveDacStatus::kOk: return "ok";
    case ValveDacStatus::kNotFinite: return "a valve DAC parameter is not finite";
    case ValveDacStatus::kBadVref: return "dac_vref_V must be within 1.8..3.6 V";
    case ValveDacStatus::kZeroGain: return "|frontend_gain| must be at least 1e-3 V/V";
    case ValveDacStatus::kNotMonotonic: return "driver_V_at_closed must lie strictly between vent and fill";
    case ValveDacStatus::kOutOfDacRange: return "a driver voltage needs a DAC voltage outside 0..VREF+";
  }
  return "unknown";
}

ValveDacStatus validate(const ValveDacParams& p) {
  const float fields[] = {p.driver_V_at_vent, p.driver_V_at_closed, p.driver_V_at_fill,
                          p.frontend_gain,    p.frontend_offset_V,  p.dac_vref_V};
  for (float f : fields) {
    if (!std::isfinite(f)) return ValveDacStatus::kNotFinite;
  }
  if (p.dac_vref_V < 1.8f || p.dac_vref_V > 3.6f) return ValveDacStatus::kBadVref;
  if (std::fabs(p.frontend_gain) < 1e-3f) return ValveDacStatus::kZeroGain;
  const bool rising = p.driver_V_at_vent < p.driver_V_at_closed && p.driver_V_at_closed < p.driver_V_at_fill;
  const bool falling = p.driver_V_at_vent > p.driver_V_at_closed && p.driver_V_at_closed > p.driver_V_at_fill;
  if (!rising && !falling) return ValveDacStatus::kNotMonotonic;
  // A millivolt of slack: the default's ends sit exactly on 0 V and VREF+, up to float rounding.
  constexpr float kSlack_V = 1e-3f;
  const float points_V[] = {p.driver_V_at_vent, p.driver_V_at_closed, p.driver_V_at_fill};
  for (float driver_V : points_V) {
    const float dac_V = dac_volts_for_driver(p, driver_V);
    if (dac_V < -kSlack_V || dac_V > p.dac_vref_V + kSlack_V) return ValveDacStatus::kOutOfDacRange;
  }
  return ValveDacStatus::kOk;
}

float valve_driver_volts(const ValveDacParams& p, float u) {
  if (std::isnan(u)) return p.driver_V_at_vent;
  const float clamped = u < -1.0f ? -1.0f : (u > 1.0f ? 1.0f : u);
  if (clamped >= 0.0f) return p.driver_V_at_closed + clamped * (p.driver_V_at_fill - p.driver_V_at_closed);
  return p.driver_V_at_closed + clamped * (p.driver_V_at_closed - p.driver_V_at_vent);
}

float dac_volts_for_driver(const ValveDacParams& p, float driver_V) {
  return (driver_V - p.frontend_offset_V) / p.frontend_gain;
}

uint16_t dac_code_for_volts(const ValveDacParams& p, float dac_V) {
  const float code = std::nearbyint(dac_V / p.dac_vref_V * static_cast<float>(kDacMaxCode));
  if (!(code > 0.0f)) return 0;  // also NaN
  if (code >= static_cast<float>(kDacMaxCode)) return kDacMaxCode;
  return static_cast<uint16_t>(code);
}

uint16_t valve_dac_code(const ValveDacParams& p, float u) {
  return dac_code_for_volts(p, dac_volts_for_driver(p, valve_driver_volts(p, u)));
}

}  // namespace softjoint::board
