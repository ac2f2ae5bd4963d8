#include "softjoint/joint/plant_monitor.hpp"

#include <cmath>

#include "softjoint/estimation/sin_cos.hpp"
#include "softjoint/joint/firmware_limits.hpp"
#include "softjoint/joint/joint_state.hpp"

namespace softjoint::joint {
namespace {

bool in_range(float v, float lo, float hi) { return v > lo && v <= hi; }

// std::fmin / std::fmax for the windows' extremes, whose inputs are finite (non-finite readings never reach
// the windows): the same values without fmin's NaN handling, which the Cortex-M4F does in a library call.
float lesser(float a, float b) { return b < a ? b : a; }
float greater(float a, float b) { return b > a ? b : a; }

// Pressure response and leak for one bladder. `rate` is |gyro|: the joint's speed, bias included.
void update_pressure(const PlantMonitorParams& p, float dt_s, float pressure_kPa, float command, float rate,
                     PressureChannelState* s) {
  // Response: the command hard in one direction, continuously, for the settle time and then a window.
  const int direction = command >= p.response_command ? 1 : (command <= -p.response_command ? -1 : 0);
  const bool judged = direction != 0 && rate <= p.max_still_rate_rad_per_s &&
                      (direction > 0 || pressure_kPa > p.response_vent_floor_kPa);
  if (!judged || direction != s->direction) {
    // A verdict stands only while the bladder is still judged: a vented joint (the safe state) at the vent
    // floor is never judged again, and a verdict kept for ever refused every reset (the soak: 160 s at 1 kPa).
    // Cleared, a fault that persists shows again at the next hard command and latches again.
    if (!judged) s->response_fault = false;
    s->direction = judged ? direction : 0;
    s->hard_s = 0.0f;
    s->window_open = false;
  } else {
    s->hard_s += dt_s;
    if (!s->window_open && s->hard_s >= p.response_settle_s) {
      s->window_open = true;
      s->window_s = 0.0f;
      s->window_start_kPa = pressure_kPa;
    } else if (s->window_open) {
      s->window_s += dt_s;
      if (s->window_s >= p.response_window_s) {
        const float moved_kPa = static_cast<float>(direction) * (pressure_kPa - s->window_start_kPa);
        s->response_fault = moved_kPa < p.response_min_change_kPa;
        s->window_s = 0.0f;  // the next window starts here (the command is still hard)
        s->window_start_kPa = pressure_kPa;
      }
    }
  }

  // Leak: consecutive windows of the mean command.
  if (s->leak_s == 0.0f) {
    s->leak_start_kPa = pressure_kPa;
    s->leak_min_kPa = s->leak_max_kPa = pressure_kPa;
    s->leak_command_sum_s = 0.0f;
    s->leak_rate_peak = 0.0f;
  }
  s->leak_min_kPa = lesser(s->leak_min_kPa, pressure_kPa);
  s->leak_max_kPa = greater(s->leak_max_kPa, pressure_kPa);
  s->leak_s += dt_s;
  s->leak_command_sum_s += command * dt_s;
  s->leak_rate_peak = greater(s->leak_rate_peak, rate);
  if (s->leak_s >= p.leak_window_s) {
    const float mean_command = s->leak_command_sum_s / s->leak_s;
    // Held throughout, not only at both ends: a window that vented and then filled again (a mode change inside
    // it, the soak's vent -> direct pressure at 73 kPa) ends where it began with a large mean command.
    const bool holds = std::fabs(pressure_kPa - s->leak_start_kPa) < p.leak_max_change_kPa &&
                       s->leak_max_kPa - s->leak_min_kPa < p.leak_max_change_kPa;
    const bool still = s->leak_rate_peak <= p.leak_still_rate_rad_per_s;
    const bool judged_leak =
        holds && still && (mean_command > 0.0f || pressure_kPa > p.response_vent_floor_kPa);
    // A window that cannot judge (the joint moved, the pressure changed) keeps the verdict of the last one.
    if (holds && still) s->leak_fault = judged_leak && std::fabs(mean_command) > p.leak_command;
    s->leak_s = 0.0f;
  }
}

// `others_changed`: a sibling reading moved this sample (the other bladder's pressure; for the gyro the
// accelerometer, for the accelerometer the gyro). A world in which everything repeats (a noise-free test
// bench, a whole sensor board stuck) is not judged here.
void update_frozen(float value, float full_scale, int samples, bool others_changed, FrozenChannelState* s) {
  // A reading at the sensor's rail repeats because the quantity is beyond the range, not because it froze.
  const bool at_rail = full_scale > 0.0f && std::fabs(value) >= 0.99f * full_scale;
  if (!s->has_last || value != s->last || at_rail) {
    s->repeats = 0;
  } else if (others_changed) {
    ++s->repeats;  // a repeat while the siblings moved; one while they too repeated neither counts nor clears
  }
  s->last = value;
  s->has_last = true;
  s->frozen = static_cast<int64_t>(s->repeats) + 1 >= samples;
}

void update_bias(const PlantMonitorParams& p, float dt_s, const estimation::ImuSample& imu, float lever_arm_m,
                 BiasWindowState* s) {
  const float angle = estimation::accel_angle_rad(imu.accel_x_m_per_s2, imu.accel_y_m_per_s2);
  const float norm =
      std::sqrt(imu.accel_x_m_per_s2 * imu.accel_x_m_per_s2 + imu.accel_y_m_per_s2 * imu.accel_y_m_per_s2);
  if (s->elapsed_s == 0.0f)
    *s = BiasWindowState{0.0f, 0.0f, imu.gyro_z_rad_per_s,     imu.gyro_z_rad_per_s, 0.0f, 0.0f,
                         0,    0,    {0.0f, 0.0f, 0.0f, 0.0f}, {0, 0, 0, 0},         true, s->fault};
  // Samples are taken at the end of their interval: the gyro integral covers (0, elapsed].
  s->elapsed_s += dt_s;
  const float t = s->elapsed_s;
  const float g = imu.gyro_z_rad_per_s;
  s->gyro_sum_s += g * dt_s;
  s->gyro_min = lesser(s->gyro_min, g);
  s->gyro_max = greater(s->gyro_max, g);
  if (std::fabs(norm - estimation::kGravity_m_per_s2) > p.accel_norm_tolerance_m_per_s2) s->still = false;
  const float quarter_s = 0.25f * p.bias_window_s;
  const float last_from_s = p.bias_window_s - quarter_s;
  const float edge_s = p.bias_edge_s;
  if (t <= quarter_s) {
    s->angle_first_sum += angle;
    ++s->first_n;
  } else if (t > last_from_s) {
    s->angle_last_sum += angle;
    ++s->last_n;
  }
  const bool edges[4] = {t <= edge_s, t > quarter_s - edge_s && t <= quarter_s,
                         t > last_from_s && t <= last_from_s + edge_s, t > p.bias_window_s - edge_s};
  for (int i = 0; i < 4; ++i) {
    if (edges[i]) {
      s->edge_sum[i] += g;
      ++s->edge_n[i];
    }
  }
  if (t >= p.bias_window_s) {
    bool complete = s->first_n > 0 && s->last_n > 0;
    for (uint32_t n : s->edge_n) complete = complete && n > 0;
    s->still = s->still && complete && s->gyro_max - s->gyro_min <= p.max_still_spread_rad_per_s;
    if (s->still) {
      float edge[4];
      for (int i = 0; i < 4; ++i) edge[i] = s->edge_sum[i] / static_cast<float>(s->edge_n[i]);
      const float span_s = quarter_s - edge_s;  // between the centres of a quarter's two edges
      const float a1 = s->angle_first_sum / static_cast<float>(s->first_n);
      const float a4 = s->angle_last_sum / static_cast<float>(s->last_n);
      // theta_acc = theta - (r / g) thetaddot cos(theta): add the quarter's mean link acceleration back.
      const float k = lever_arm_m / estimation::kGravity_m_per_s2;
      const float theta1 = a1 + k * (edge[1] - edge[0]) / span_s * estimation::sin_cos(a1).cos;
      const float theta4 = a4 + k * (edge[3] - edge[2]) / span_s * estimation::sin_cos(a4).cos;
      // The two quarters' centres are 0.75 window apart.
      const float angle_rate = (theta4 - theta1) / (0.75f * t);
      const float gyro_mean = s->gyro_sum_s / t;
      s->fault = std::fabs(gyro_mean - angle_rate) > p.gyro_bias_max_rad_per_s;
    }
    s->elapsed_s = 0.0f;
  }
}

}  // namespace

PlantMonitorParamsStatus validate(const PlantMonitorParams& p) {
  using L = FirmwareLimits;
  const float values[] = {p.response_command,
                          p.response_settle_s,
                          p.response_window_s,
                          p.response_min_change_kPa,
                          p.response_vent_floor_kPa,
                          p.max_still_rate_rad_per_s,
                          p.leak_window_s,
                          p.leak_command,
                          p.leak_max_change_kPa,
                          p.leak_still_rate_rad_per_s,
                          p.gyro_full_scale_rad_per_s,
                          p.accel_full_scale_m_per_s2,
                          p.bias_window_s,
                          p.bias_edge_s,
                          p.gyro_bias_max_rad_per_s,
                          p.max_still_spread_rad_per_s,
                          p.accel_norm_tolerance_m_per_s2};
  for (float v : values) {
    if (!std::isfinite(v)) return PlantMonitorParamsStatus::kNonFinite;
  }
  const bool ok = in_range(p.response_command, 0.1f, 1.0f) && p.response_settle_s >= 0.0f &&
                  p.response_settle_s + p.response_window_s <= L::kMaxMonitorWindow_s &&
                  in_range(p.response_window_s, 0.0f, L::kMaxMonitorWindow_s) &&
                  in_range(p.response_min_change_kPa, 0.0f, L::kMaxResponseChange_kPa) &&
                  p.response_vent_floor_kPa >= 0.0f && p.response_vent_floor_kPa <= 50.0f &&
                  in_range(p.max_still_rate_rad_per_s, 0.0f, 5.0f) &&
                  in_range(p.leak_window_s, 0.0f, L::kMaxMonitorWindow_s) &&
                  in_range(p.leak_command, 0.0f, L::kMaxLeakCommand) &&
                  in_range(p.leak_max_change_kPa, 0.0f, 10.0f) &&
                  in_range(p.leak_still_rate_rad_per_s, 0.0f, 5.0f) && p.frozen_samples >= 2 &&
                  p.frozen_samples <= static_cast<int>(L::kMaxFrozenSamples) &&
                  in_range(p.gyro_full_scale_rad_per_s, 0.0f, L::kMaxGyro_rad_per_s) &&
                  in_range(p.accel_full_scale_m_per_s2, 0.0f, 200.0f) &&
                  in_range(p.bias_window_s, 0.004f, L::kMaxMonitorWindow_s) &&
                  in_range(p.bias_edge_s, 0.0f, 0.1f * p.bias_window_s) &&
                  in_range(p.gyro_bias_max_rad_per_s, 0.0f, L::kMaxGyroBiasBound_rad_per_s) &&
                  in_range(p.max_still_spread_rad_per_s, 0.0f, 1.0f) &&
                  in_range(p.accel_norm_tolerance_m_per_s2, 0.0f, 5.0f);
  return ok ? PlantMonitorParamsStatus::kOk : PlantMonitorParamsStatus::kOutOfRange;
}

uint16_t plant_monitor_update(const PlantMonitorParams& p, const PlantMonitorInputs& in,
                              PlantMonitorState* s) {
  const float dt_s = std::isfinite(in.dt_s) && in.dt_s > 0.0f ? in.dt_s : 0.0f;
  if (in.imu_fresh && std::isfinite(in.imu.gyro_z_rad_per_s))
    s->last_gyro_rad_per_s = in.imu.gyro_z_rad_per_s;
  const float rate = std::fabs(s->last_gyro_rad_per_s);
  // A sibling "moved" by more than a float rounding of a converged, noise-free signal and less than any of
  // the sensors' ADC steps (pressure 0.053 kPa, gyro 2.7e-4 rad/s, accelerometer 1.2e-3 m/s^2).
  constexpr float kMoved = 1e-4f;
  auto changed = [](const FrozenChannelState& f, float v) {
    return !f.has_last || !(std::fabs(v - f.last) <= kMoved);
  };
  if (in.pressure_fresh) {
    const bool moved[2] = {changed(s->frozen[0], in.pressure_kPa[0]),
                           changed(s->frozen[1], in.pressure_kPa[1])};
    for (int i = 0; i < 2; ++i) {
      const float pk = in.pressure_kPa[i];
      // A vented bladder near 0 psig (below the vent floor, not filling) holds still: its reading may repeat.
      const bool can_move = in.valve_command[i] > 0.0f || pk > p.response_vent_floor_kPa;
      update_frozen(pk, 0.0f, p.frozen_samples, moved[1 - i] && can_move, &s->frozen[i]);
      // A non-finite reading is the supervisor's (kFaultNonFinite); it would poison the windows.
      if (std::isfinite(pk) && std::isfinite(in.valve_command[i])) {
        update_pressure(p, dt_s, pk, in.valve_command[i], rate, &s->pressure[i]);
      }
    }
  }
  if (in.imu_fresh) {
    const bool gyro_moved = changed(s->frozen[2], in.imu.gyro_z_rad_per_s);
    const bool accel_moved =
        changed(s->frozen[3], in.imu.accel_x_m_per_s2) || changed(s->frozen[4], in.imu.accel_y_m_per_s2);
    update_frozen(in.imu.gyro_z_rad_per_s, p.gyro_full_scale_rad_per_s, p.frozen_samples, accel_moved,
                  &s->frozen[2]);
    // The accelerometer is one sensor: frozen when both axes repeat (at rest its radial axis, g cos(theta),
    // may legitimately sit on one code while the tangential one moves).
    const bool accel_x_same = s->frozen[3].has_last && in.imu.accel_x_m_per_s2 == s->frozen[3].last;
    update_frozen(in.imu.accel_y_m_per_s2, p.accel_full_scale_m_per_s2, p.frozen_samples,
                  gyro_moved && accel_x_same, &s->frozen[4]);
    update_frozen(in.imu.accel_x_m_per_s2, p.accel_full_scale_m_per_s2, p.frozen_samples,
                  gyro_moved && s->frozen[4].repeats > 0, &s->frozen[3]);
    if (std::isfinite(in.imu.gyro_z_rad_per_s) && std::isfinite(in.imu.accel_x_m_per_s2) &&
        std::isfinite(in.imu.accel_y_m_per_s2)) {
      update_bias(p, dt_s, in.imu, in.lever_arm_m, &s->bias);
    }
  }
  return plant_monitor_faults(*s);
}

uint16_t plant_monitor_faults(const PlantMonitorState& s) {
  uint16_t faults = 0;
  for (const PressureChannelState& c : s.pressure) {
    if (c.response_fault) faults |= kFaultPressureResponse;
    if (c.leak_fault) faults |= kFaultLeak;
  }
  for (const FrozenChannelState& f : s.frozen) {
    if (f.frozen) faults |= kFaultSensorFrozen;
  }
  if (s.bias.fault) faults |= kFaultGyroBias;
  return faults;
}

}  // namespace softjoint::joint
