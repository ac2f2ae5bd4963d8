#include "pressure_scale.hpp"

#include <cmath>

namespace softjoint::board {

const char* to_string(PressureSensorStatus status) {
  switch (status) {
    case PressureSensorStatus::kOk: return "ok";
    case PressureSensorStatus::kNotFinite: return "a pressure sensor parameter is not finite";
    case PressureSensorStatus::kBadVref: return "adc_vref_V must be within 1.8..3.6 V";
    case PressureSensorStatus::kBadDivider: return "divider_gain must be in (0, 1]";
    case PressureSensorStatus::kBadSpan: return "span_kPa_per_V must be positive";
    case PressureSensorStatus::kBadValidBand:
      return "valid_min_V must be below valid_max_V, and valid_max_V * divider_gain within VREF+";
  }
  return "unknown";
}

PressureSensorStatus validate(const PressureSensorParams& p) {
  const float fields[] = {p.adc_vref_V,     p.divider_gain, p.sensor_V_at_zero,
                          p.span_kPa_per_V, p.valid_min_V,  p.valid_max_V};
  for (float f : fields) {
    if (!std::isfinite(f)) return PressureSensorStatus::kNotFinite;
  }
  if (p.adc_vref_V < 1.8f || p.adc_vref_V > 3.6f) return PressureSensorStatus::kBadVref;
  if (!(p.divider_gain > 0.0f) || p.divider_gain > 1.0f) return PressureSensorStatus::kBadDivider;
  if (!(p.span_kPa_per_V > 0.0f)) return PressureSensorStatus::kBadSpan;
  // A band the ADC cannot see would make every reading "plausible" at the rail.
  if (!(p.valid_min_V < p.valid_max_V) || p.valid_min_V < 0.0f || p.valid_max_V * p.divider_gain > p.adc_vref_V)
    return PressureSensorStatus::kBadValidBand;
  return PressureSensorStatus::kOk;
}

PressureReading pressure_from_counts(const PressureSensorParams& p, float counts) {
  PressureReading r;
  const float adc_V = counts / static_cast<float>(kAdcMaxCount) * p.adc_vref_V;
  r.sensor_V = adc_V / p.divider_gain;
  r.pressure_kPa = (r.sensor_V - p.sensor_V_at_zero) * p.span_kPa_per_V;
  r.plausible = std::isfinite(r.sensor_V) && r.sensor_V >= p.valid_min_V && r.sensor_V <= p.valid_max_V;
  return r;
}

float mean_channel_counts(const volatile uint16_t* buffer, size_t scans, size_t channels, size_t channel) {
  if (buffer == nullptr || scans == 0 || channels == 0 || channel >= channels) return 0.0f;
  uint32_t sum = 0;  // 4095 * scans fits for any buffer this board can hold
  for (size_t s = 0; s < scans; ++s) sum += buffer[s * channels + channel];
  return static_cast<float>(sum) / static_cast<float>(scans);
}

}  // namespace softjoint::board
