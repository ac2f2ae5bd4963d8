#pragma once
// ADC counts -> bladder pressure (kPa gauge) for the two pressure sensors. Pure arithmetic (host-tested).
//
// The default sensor is a ratiometric 0.5..4.5 V gauge transducer for 0..206.8 kPa (30 psig, above the 25 psig
// supply), read through a resistor divider that brings 4.5 V down to 3.0 V (gain 2/3) on a 3.3 V ADC. A reading
// outside the sensor's valid output band means a broken wire or a short, not a pressure: it is reported as
// implausible rather than clamped, so the controller's staleness check sees it.
// ADC: 12 bits right-aligned, V = counts / 4095 * VREF+ (RM0090 13.3).

#include <cstddef>
#include <cstdint>

namespace softjoint::board {

struct PressureSensorParams {
  float adc_vref_V = 3.3f;
  float divider_gain = 2.0f / 3.0f;  // ADC volts per sensor volt
  float sensor_V_at_zero = 0.5f;     // sensor output at 0 kPa gauge
  float span_kPa_per_V = 206.8f / 4.0f;
  float valid_min_V = 0.25f;         // sensor outputs outside [valid_min_V, valid_max_V] are faults
  float valid_max_V = 4.75f;
};

enum class PressureSensorStatus : uint8_t {
  kOk = 0,
  kNotFinite,
  kBadVref,         // outside 1.8..3.6 V
  kBadDivider,      // divider gain not in (0, 1]
  kBadSpan,         // span not positive
  kBadValidBand,    // valid_min_V >= valid_max_V, or the band cannot reach the ADC (max above VREF+ / divider)
};

const char* to_string(PressureSensorStatus status);
PressureSensorStatus validate(const PressureSensorParams& params);

struct PressureReading {
  float pressure_kPa = 0.0f;  // gauge
  float sensor_V = 0.0f;      // at the sensor, before the divider
  bool plausible = false;     // sensor_V within the valid band
};

inline constexpr uint16_t kAdcMaxCount = 4095;

// One reading from a (possibly averaged, hence float) count. params must have passed validate().
PressureReading pressure_from_counts(const PressureSensorParams& params, float counts);

// The mean of one channel in a DMA buffer of `scans` interleaved scans of `channels` samples each (the ADC scan
// order: buffer[scan * channels + channel]). 0 when scans or channels is 0 or channel is out of range.
float mean_channel_counts(const volatile uint16_t* buffer, size_t scans, size_t channels, size_t channel);

}  // namespace softjoint::board
