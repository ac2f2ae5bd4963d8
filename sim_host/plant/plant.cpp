#include "plant.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pneumatics.hpp"

namespace softjoint::sim {
namespace {

enum : int { kS0 = 0, kSd0 = 1, kS1 = 2, kSd1 = 3, kP0 = 4, kP1 = 5, kTheta = 6, kOmega = 7, kZ = 8, kM0 = 9, kM1 = 10 };

constexpr double kTwoPi = 6.283185307179586;

double sign(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }

double quantise(double value, double lsb, double range) {
  const double clamped = std::clamp(value, -range, range);
  return lsb * std::round(clamped / lsb);
}

}  // namespace

Plant::Plant(const PlantParams& params, uint64_t seed) : p_(params), rng_(seed) {
  x_.fill(0.0);
  x_[kP0] = p_.atmospheric_pressure_Pa + p_.initial_pressure_0_Pa;
  x_[kP1] = p_.atmospheric_pressure_Pa + p_.initial_pressure_1_Pa;
  x_[kTheta] = p_.initial_angle_rad;
  for (int i = 0; i < 2; ++i) {
    const double p_abs = x_[kP0 + i];
    const double v = bladder_volume_m3(i, x_[kTheta], p_abs - p_.atmospheric_pressure_Pa);
    x_[kM0 + i] = p_abs * v / (p_.gas_constant_J_per_kg_K * p_.gas_temperature_K);
  }
  // Fixed per-unit errors, drawn once in a fixed order.
  pressure_offset_Pa_[0] = p_.pressure_offset_sd_Pa * rng_.normal();
  pressure_offset_Pa_[1] = p_.pressure_offset_sd_Pa * rng_.normal();
  gyro_bias_rad_per_s_ = p_.gyro_bias_sd_rad_per_s * rng_.normal();
  accel_bias_m_per_s2_[0] = p_.accel_bias_sd_m_per_s2 * rng_.normal();
  accel_bias_m_per_s2_[1] = p_.accel_bias_sd_m_per_s2 * rng_.normal();
  measure();
}

void Plant::set_valve_commands(float u0, float u1) {
  // NaN commands close the valve rather than poisoning the state.
  command_[0] = std::isfinite(u0) ? std::clamp(static_cast<double>(u0), -1.0, 1.0) : 0.0;
  command_[1] = std::isfinite(u1) ? std::clamp(static_cast<double>(u1), -1.0, 1.0) : 0.0;
}

void Plant::set_external_torque_Nm(double torque_Nm) {
  external_torque_Nm_ = std::isfinite(torque_Nm) ? torque_Nm : 0.0;
}

bool Plant::add_fault(const FaultEvent& fault, std::string* error) {
  if (!validate_fault(fault, error)) return false;
  faults_.push_back(fault);
  return true;
}

void Plant::set_ideal_pressure(int channel, double gauge_Pa) {
  if (channel < 0 || channel > 1 || !std::isfinite(gauge_Pa)) return;
  ideal_[channel] = true;
  ideal_abs_Pa_[channel] = std::max(1.0, p_.atmospheric_pressure_Pa + gauge_Pa);
  x_[kP0 + channel] = ideal_abs_Pa_[channel];
}

void Plant::clear_ideal_pressure(int channel) {
  if (channel < 0 || channel > 1) return;
  ideal_[channel] = false;
  // The air now in the bladder, so that the mass bookkeeping restarts consistently.
  const double v = bladder_volume_m3(channel, x_[kTheta], x_[kP0 + channel] - p_.atmospheric_pressure_Pa);
  x_[kM0 + channel] = x_[kP0 + channel] * v / (p_.gas_constant_J_per_kg_K * p_.gas_temperature_K);
}

double Plant::bladder_dvolume_m3_per_rad(int i, double theta) const {
  const double s = i == 0 ? 1.0 : -1.0;
  const double m = p_.swept_volume_m3_per_rad * (i == 0 ? p_.arm_factor_0 : p_.arm_factor_1);
  return s * m * (1.0 - s * theta / p_.volume_curvature_rad);
}

double Plant::bladder_volume_m3(int i, double theta, double p_gauge_Pa) const {
  const double s = i == 0 ? 1.0 : -1.0;
  const double m = p_.swept_volume_m3_per_rad * (i == 0 ? p_.arm_factor_0 : p_.arm_factor_1);
  const double v = p_.dead_volume_m3 + p_.bladder_volume_m3 +
                   s * m * (theta - s * theta * theta / (2.0 * p_.volume_curvature_rad)) +
                   p_.bladder_compliance_m3_per_Pa * p_gauge_Pa;
  // A bladder squeezed flat keeps the dead volume; stops the ODE from dividing by ~0.
  return std::max(v, 0.5 * p_.dead_volume_m3 + 1e-6);
}

double Plant::pneumatic_torque_Nm(double theta, double p0, double p1) const {
  // tau = sum_i p_i dV_i/dtheta (virtual work), which is PLANT.md's
  // m_0 p_0 (1 - theta/theta_m) - m_1 p_1 (1 + theta/theta_m).
  return p0 * bladder_dvolume_m3_per_rad(0, theta) + p1 * bladder_dvolume_m3_per_rad(1, theta);
}

Plant::Inputs Plant::inputs_at(double t) const {
  Inputs in{};
  in.command = command_;
  in.supply_abs_Pa = p_.atmospheric_pressure_Pa + p_.supply_pressure_Pa;
  in.external_torque_Nm = external_torque_Nm_;
  for (const FaultEvent& f : faults_) {
    if (!f.active_at(t)) continue;
    switch (f.type) {
      case FaultType::kValveStuck:
        in.stuck[f.channel] = true;
        in.stuck_position[f.channel] = f.magnitude;
        break;
      case FaultType::kValveLeak:
      case FaultType::kBurstBladder:
        in.extra_vent_C[f.channel] += f.magnitude * p_.valve_conductance_m3_per_s_Pa;
        break;
      case FaultType::kSupplyDrop:
        in.supply_abs_Pa = std::max(p_.atmospheric_pressure_Pa, in.supply_abs_Pa - f.magnitude);
        break;
      case FaultType::kExternalTorquePulse:
        in.external_torque_Nm += f.magnitude;
        break;
      default:
        break;  // sensor faults act in measure()
    }
  }
  return in;
}

Plant::State Plant::derivative(const State& x, const Inputs& in, Derived* d) const {
  State dx{};
  const double wn = kTwoPi * p_.spool_natural_frequency_Hz;
  const double theta = x[kTheta];
  const double omega = x[kOmega];
  const double p_atm = p_.atmospheric_pressure_Pa;
  const double rt = p_.gas_constant_J_per_kg_K * p_.gas_temperature_K;
  const double n = p_.polytropic_index;
  std::array<double, 2> gauge{};

  for (int i = 0; i < 2; ++i) {
    const int s_idx = i == 0 ? kS0 : kS1;
    double spool = std::clamp(x[s_idx], -1.0, 1.0);
    if (in.stuck[i]) {
      spool = in.stuck_position[i];
      dx[s_idx] = 0.0;
      dx[s_idx + 1] = 0.0;
    } else {
      dx[s_idx] = x[s_idx + 1];
      dx[s_idx + 1] = wn * wn * (in.command[i] - x[s_idx]) - 2.0 * p_.spool_damping_ratio * wn * x[s_idx + 1];
    }
    const double p_abs = std::max(x[kP0 + i], 1.0);
    gauge[i] = p_abs - p_atm;

    OrificeParams fill{fill_fraction(spool, p_.valve_deadband) * p_.valve_conductance_m3_per_s_Pa,
                       p_.valve_critical_ratio_fill, p_.flow_linear_ratio, p_.reference_density_kg_per_m3,
                       p_.reference_temperature_K, p_.reference_temperature_K};
    OrificeParams vent{(vent_fraction(spool, p_.valve_deadband) + p_.valve_leak_fraction) *
                               p_.valve_conductance_m3_per_s_Pa +
                           in.extra_vent_C[i],
                       p_.valve_critical_ratio_vent, p_.flow_linear_ratio, p_.reference_density_kg_per_m3,
                       p_.reference_temperature_K, p_.gas_temperature_K};
    const double mdot_in = orifice_mass_flow(fill, in.supply_abs_Pa, p_abs);
    const double mdot_out = orifice_mass_flow(vent, p_abs, p_atm);

    const double volume = bladder_volume_m3(i, theta, gauge[i]);
    const double dvdtheta = bladder_dvolume_m3_per_rad(i, theta);
    dx[kP0 + i] = (n * rt * (mdot_in - mdot_out) - n * p_abs * dvdtheta * omega) /
                  (volume + n * p_abs * p_.bladder_compliance_m3_per_Pa);
    dx[kM0 + i] = mdot_in - mdot_out;
    if (ideal_[i]) {
      dx[kP0 + i] = 0.0;
      dx[kM0 + i] = 0.0;
    }
    if (d != nullptr) {
      d->mdot_in[i] = mdot_in;
      d->mdot_out[i] = mdot_out;
      d->volume[i] = volume;
    }
  }

  // Bouc-Wen with beta = gamma = 0.5, exponent 1: z saturates at +/-1 after a few theta_y of travel.
  const double z = x[kZ];
  dx[kZ] = omega / p_.hysteresis_yield_angle_rad * (1.0 - std::fabs(z) * (0.5 * sign(omega * z) + 0.5));
  const double tau_h = (p_.hysteresis_torque_Nm + p_.hysteresis_pressure_coeff_Nm_per_Pa * (gauge[0] + gauge[1])) * z;

  // End stop: a stiff spring-damper that only pushes (never sticks the link to the stop).
  double tau_stop = 0.0;
  if (theta > p_.joint_limit_max_rad) {
    tau_stop = std::max(0.0, p_.end_stop_stiffness_Nm_per_rad * (theta - p_.joint_limit_max_rad) +
                                 p_.end_stop_damping_Nm_s_per_rad * omega);
  } else if (theta < p_.joint_limit_min_rad) {
    tau_stop = std::min(0.0, p_.end_stop_stiffness_Nm_per_rad * (theta - p_.joint_limit_min_rad) +
                                 p_.end_stop_damping_Nm_s_per_rad * omega);
  }

  const double e = theta - p_.elastic_offset_rad;
  const double tau_p = pneumatic_torque_Nm(theta, gauge[0], gauge[1]);
  const double tau = tau_p - p_.elastic_stiffness_Nm_per_rad * e - p_.cubic_stiffness_Nm_per_rad3 * e * e * e -
                     p_.damping_Nm_s_per_rad * omega - tau_h -
                     p_.link_mass_kg * p_.gravity_m_per_s2 * p_.link_com_distance_m *
                         std::sin(theta + p_.gravity_mount_angle_rad) -
                     tau_stop + in.external_torque_Nm;
  dx[kTheta] = omega;
  dx[kOmega] = tau / p_.inertia_kg_m2;
  if (d != nullptr) {
    d->tau_p = tau_p;
    d->tau_h = tau_h;
    d->tau_stop = tau_stop;
    d->accel = dx[kOmega];
  }
  return dx;
}

void Plant::substep(double h) {
  const Inputs in = inputs_at(time_s_);
  for (int i = 0; i < 2; ++i) {
    if (ideal_[i]) x_[kP0 + i] = ideal_abs_Pa_[i];
    if (in.stuck[i]) {
      x_[i == 0 ? kS0 : kS1] = in.stuck_position[i];
      x_[i == 0 ? kSd0 : kSd1] = 0.0;
    }
  }
  auto add = [](const State& a, const State& b, double k) {
    State r;
    for (int j = 0; j < kN; ++j) r[j] = a[j] + k * b[j];
    return r;
  };
  const State k1 = derivative(x_, in, nullptr);
  const State k2 = derivative(add(x_, k1, 0.5 * h), in, nullptr);
  const State k3 = derivative(add(x_, k2, 0.5 * h), in, nullptr);
  const State k4 = derivative(add(x_, k3, h), in, nullptr);
  for (int j = 0; j < kN; ++j) x_[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);

  // Hard spool travel limits: the spool stops at the end of its bore.
  for (int s_idx : {kS0, kS1}) {
    if (std::fabs(x_[s_idx]) > 1.0) {
      x_[s_idx] = std::clamp(x_[s_idx], -1.0, 1.0);
      if (x_[s_idx + 1] * x_[s_idx] > 0.0) x_[s_idx + 1] = 0.0;
    }
  }
  x_[kZ] = std::clamp(x_[kZ], -1.0, 1.0);
  time_s_ += h;
}

void Plant::advance(double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return;
  const long n = std::max(1L, std::lround(dt_s / p_.substep_s));
  const double h = dt_s / static_cast<double>(n);
  const double eps = 1e-3 * h;
  for (long k = 0; k < n; ++k) {
    substep(h);
    while (time_s_ + eps >= next_measure_s_) measure();
    // Publish what has come out of the delay lines.
    while (!pressure_queue_.empty() && pressure_queue_.front().visible_s <= time_s_ + eps) {
      const PlantSensors& v = pressure_queue_.front().value;
      published_.time_s = v.time_s;
      published_.pressure_kPa = v.pressure_kPa;
      published_.pressure_valid = v.pressure_valid;
      pressure_queue_.pop_front();
    }
    while (!imu_queue_.empty() && imu_queue_.front().visible_s <= time_s_ + eps) {
      const PlantSensors& v = imu_queue_.front().value;
      published_.imu_time_s = v.imu_time_s;
      published_.imu = v.imu;
      published_.gyro_valid = v.gyro_valid;
      published_.accel_valid = v.accel_valid;
      imu_queue_.pop_front();
    }
  }
}

double Plant::sensor_fault_offset(int channel, double t) const {
  double offset = 0.0;
  for (const FaultEvent& f : faults_) {
    if (f.type == FaultType::kSensorDrift && f.channel == channel && f.active_at(t)) {
      offset += f.magnitude * (t - f.start_s);
    }
  }
  return offset;
}

void Plant::measure() {
  const double t = time_s_;
  const double period = p_.sensor_period_s;
  next_measure_s_ = (std::floor(t / period + 0.5) + 1.0) * period;

  // Every tick draws the same number of random numbers, faults or not, so a fault never shifts the noise.
  const double n_p0 = rng_.normal();
  const double n_p1 = rng_.normal();
  const double n_g = rng_.normal();
  const double n_w = rng_.normal();
  const double n_ax = rng_.normal();
  const double n_ay = rng_.normal();

  gyro_bias_rad_per_s_ += p_.gyro_bias_walk_rad_per_s_sqrt_s * std::sqrt(period) * n_w;
  double gyro_bias_step = 0.0;
  for (const FaultEvent& f : faults_) {
    if (f.type == FaultType::kGyroBiasStep && f.active_at(t)) gyro_bias_step += f.magnitude;
  }

  // Fault state per sensor channel.
  std::array<bool, 4> dropout{}, freeze{}, nan{};
  for (const FaultEvent& f : faults_) {
    if (!f.active_at(t)) continue;
    if (f.type == FaultType::kSensorDropout) dropout[f.channel] = true;
    if (f.type == FaultType::kSensorFreeze) freeze[f.channel] = true;
    if (f.type == FaultType::kSensorNaN) nan[f.channel] = true;
  }
  const double quiet_nan = std::numeric_limits<double>::quiet_NaN();

  PlantSensors out;
  out.time_s = t;
  out.imu_time_s = t;

  // Pressure sensors: gauge pressure + offset + noise (+ drift), ADC over the sensor range.
  const double levels = std::pow(2.0, std::round(p_.pressure_adc_bits)) - 1.0;
  const double lsb = (p_.pressure_range_max_Pa - p_.pressure_range_min_Pa) / levels;
  const double noise_p[2] = {n_p0, n_p1};
  for (int i = 0; i < 2; ++i) {
    const double gauge = x_[kP0 + i] - p_.atmospheric_pressure_Pa;
    const double raw = gauge + pressure_offset_Pa_[i] + p_.pressure_noise_sd_Pa * noise_p[i] + sensor_fault_offset(i, t);
    const double code = std::clamp(std::round((raw - p_.pressure_range_min_Pa) / lsb), 0.0, levels);
    double value_kPa = (p_.pressure_range_min_Pa + code * lsb) * 1e-3;
    bool valid = true;
    if (dropout[i]) {
      value_kPa = held_pressure_kPa_[i];
      valid = false;
    } else if (freeze[i]) {
      value_kPa = held_pressure_kPa_[i];
    } else if (nan[i]) {
      value_kPa = quiet_nan;
    } else {
      held_pressure_kPa_[i] = value_kPa;
    }
    out.pressure_kPa[i] = static_cast<float>(value_kPa);
    out.pressure_valid[i] = valid;
  }

  // IMU: rate gyro about the joint axis and the specific force in link axes (imu_sample.hpp convention).
  Derived d{};
  derivative(x_, inputs_at(t), &d);
  const double theta = x_[kTheta];
  const double omega = x_[kOmega];
  const double sqrt_rate = std::sqrt(1.0 / period);
  double gyro = omega + gyro_bias_rad_per_s_ + gyro_bias_step +
                p_.gyro_noise_density_rad_per_s_sqrtHz * sqrt_rate * n_g + sensor_fault_offset(kSensorGyro, t);
  gyro = quantise(gyro, p_.gyro_lsb_rad_per_s, p_.gyro_range_rad_per_s);
  const double g = p_.gravity_m_per_s2;
  const double r = p_.imu_radius_m;
  const double accel_noise = p_.accel_noise_density_m_per_s2_sqrtHz * sqrt_rate;
  const double drift_a = sensor_fault_offset(kSensorAccel, t);
  double fx = -g * std::sin(theta) + r * d.accel + accel_bias_m_per_s2_[0] + accel_noise * n_ax + drift_a;
  double fy = g * std::cos(theta) - r * omega * omega + accel_bias_m_per_s2_[1] + accel_noise * n_ay + drift_a;
  fx = quantise(fx, p_.accel_lsb_m_per_s2, p_.accel_range_m_per_s2);
  fy = quantise(fy, p_.accel_lsb_m_per_s2, p_.accel_range_m_per_s2);

  out.gyro_valid = !dropout[kSensorGyro];
  if (dropout[kSensorGyro] || freeze[kSensorGyro]) {
    gyro = held_gyro_;
  } else if (nan[kSensorGyro]) {
    gyro = quiet_nan;
  } else {
    held_gyro_ = gyro;
  }
  out.accel_valid = !dropout[kSensorAccel];
  if (dropout[kSensorAccel] || freeze[kSensorAccel]) {
    fx = held_accel_[0];
    fy = held_accel_[1];
  } else if (nan[kSensorAccel]) {
    fx = quiet_nan;
    fy = quiet_nan;
  } else {
    held_accel_ = {fx, fy};
  }
  out.imu.gyro_z_rad_per_s = static_cast<float>(gyro);
  out.imu.accel_x_m_per_s2 = static_cast<float>(fx);
  out.imu.accel_y_m_per_s2 = static_cast<float>(fy);

  pressure_queue_.push_back(Pending{t + p_.pressure_delay_s, out});
  imu_queue_.push_back(Pending{t + p_.imu_delay_s, out});
  if (t == 0.0 && p_.pressure_delay_s == 0.0 && p_.imu_delay_s == 0.0) {
    published_ = out;
    pressure_queue_.clear();
    imu_queue_.clear();
  }
}

PlantTruth Plant::truth() const {
  Derived d{};
  const Inputs in = inputs_at(time_s_);
  derivative(x_, in, &d);
  PlantTruth t;
  t.time_s = time_s_;
  t.theta_rad = x_[kTheta];
  t.thetadot_rad_per_s = x_[kOmega];
  t.thetaddot_rad_per_s2 = d.accel;
  for (int i = 0; i < 2; ++i) {
    t.pressure_Pa[i] = x_[kP0 + i] - p_.atmospheric_pressure_Pa;
    t.air_mass_kg[i] = x_[kM0 + i];
    t.volume_m3[i] = d.volume[i];
    t.spool[i] = in.stuck[i] ? in.stuck_position[i] : x_[i == 0 ? kS0 : kS1];
    t.mass_flow_in_kg_per_s[i] = d.mdot_in[i];
    t.mass_flow_out_kg_per_s[i] = d.mdot_out[i];
  }
  t.bouc_wen_z = x_[kZ];
  t.pneumatic_torque_Nm = d.tau_p;
  t.hysteresis_torque_Nm = d.tau_h;
  t.end_stop_torque_Nm = d.tau_stop;
  t.external_torque_Nm = in.external_torque_Nm;
  t.supply_pressure_Pa = in.supply_abs_Pa - p_.atmospheric_pressure_Pa;
  double step = 0.0;
  for (const FaultEvent& f : faults_) {
    if (f.type == FaultType::kGyroBiasStep && f.active_at(time_s_)) step += f.magnitude;
  }
  t.gyro_bias_rad_per_s = gyro_bias_rad_per_s_ + step;
  return t;
}

}  // namespace softjoint::sim
