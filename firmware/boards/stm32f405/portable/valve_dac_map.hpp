#pragma once
// Valve command -> DAC code for the two Enfield valve drivers. Pure arithmetic (host-tested).
//
// The controller's output per valve is u in [-1, 1] (core's TickOutputs::valve_command, PLANT.md: + fills,
// - vents, 0 closed centre). The driver takes a command voltage; a front-end amplifier between the DAC pin and the
// driver input gives driver_V = frontend_gain * dac_V + frontend_offset_V (the default: a +/-10 V driver input
// from a 0..3.3 V DAC, gain 20/3.3, offset -10 V). u maps piecewise linearly through three driver voltages
// (vent, closed, fill), so a valve with an off-centre null or asymmetric gain is one parameter set away.
// DAC: 12 bits right-aligned, dac_V = code / 4095 * VREF+ (RM0090 14.3.5).

#include <cstdint>

namespace softjoint::board {

struct ValveDacParams {
  float driver_V_at_vent = -10.0f;   // driver input for u = -1 (fully venting)
  float driver_V_at_closed = 0.0f;   // u = 0 (closed centre)
  float driver_V_at_fill = 10.0f;    // u = +1 (fully filling)
  float frontend_gain = 20.0f / 3.3f;  // driver volts per DAC volt
  float frontend_offset_V = -10.0f;    // driver volts at DAC 0 V
  float dac_vref_V = 3.3f;             // VREF+ of the board
};

enum class ValveDacStatus : uint8_t {
  kOk = 0,
  kNotFinite,      // a field is NaN or infinite
  kBadVref,        // VREF+ outside the 1.8..3.6 V the chip allows
  kZeroGain,       // |frontend_gain| below 1e-3: the DAC could not move the driver
  kNotMonotonic,   // closed is not strictly between vent and fill
  kOutOfDacRange,  // a driver voltage needs a DAC voltage outside 0..VREF+
};

const char* to_string(ValveDacStatus status);
ValveDacStatus validate(const ValveDacParams& params);

inline constexpr uint16_t kDacMaxCode = 4095;

// The driver voltage for u (clamped to [-1, 1]; NaN gives the vent voltage: the safe direction).
float valve_driver_volts(const ValveDacParams& params, float u);
// The DAC voltage that makes driver_V at the driver (not clamped).
float dac_volts_for_driver(const ValveDacParams& params, float driver_V);
// The 12-bit code for a DAC voltage, rounded to nearest and clamped to 0..4095.
uint16_t dac_code_for_volts(const ValveDacParams& params, float dac_V);
// All three steps. params must have passed validate().
uint16_t valve_dac_code(const ValveDacParams& params, float u);

}  // namespace softjoint::board
