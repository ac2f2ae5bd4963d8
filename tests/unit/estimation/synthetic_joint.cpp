#include "synthetic_joint.hpp"

#include <array>
#include <cmath>

namespace softjoint::estimation::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.80665;

using PlantState = std::array<double, 3>;  // theta, thetadot, p

PlantState derivative(const PlantParams& pp, const PlantState& s, double ref) {
  const double wn = pp.natural_frequency_rad_per_s;
  return {s[1], wn * wn * (s[2] - s[0]) - 2.0 * pp.damping_ratio * wn * s[1],
          pp.pressure_pole_per_s * (ref - s[2])};
}

PlantState axpy(const PlantState& x, double h, const PlantState& d) {
  return {x[0] + h * d[0], x[1] + h * d[1], x[2] + h * d[2]};
}

PlantState rk4(const PlantParams& pp, const PlantState& s, double ref, double dt) {
  const PlantState k1 = derivative(pp, s, ref);
  const PlantState k2 = derivative(pp, axpy(s, 0.5 * dt, k1), ref);
  const PlantState k3 = derivative(pp, axpy(s, 0.5 * dt, k2), ref);
  const PlantState k4 = derivative(pp, axpy(s, dt, k3), ref);
  PlantState out;
  for (int i = 0; i < 3; ++i) out[i] = s[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  return out;
}

}  // namespace

Reference step_sequence(double dwell_s) {
  // -60, -30, 0, 30, 60, 30, 0, -30, ... deg
  return [dwell_s](double t) {
    static constexpr double kLevels_deg[] = {0.0, 30.0, 60.0, 30.0, 0.0, -30.0, -60.0, -30.0};
    const auto k = static_cast<long>(std::floor(t / dwell_s));
    return kLevels_deg[static_cast<std::size_t>(k % 8)] * kPi / 180.0;
  };
}

Reference sine(double amplitude_rad, double frequency_Hz, double start_s) {
  return [amplitude_rad, frequency_Hz, start_s](double t) {
    return t < start_s ? 0.0 : amplitude_rad * std::sin(2.0 * kPi * frequency_Hz * (t - start_s));
  };
}

SimRun simulate(const PlantParams& plant, const ImuNoise& noise, const Reference& reference, double dt_s,
                int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  SimRun run;
  run.dt_s = dt_s;
  run.truth.reserve(static_cast<std::size_t>(n));
  run.imu.reserve(static_cast<std::size_t>(n));
  const double theta0 = reference(0.0);
  PlantState s = {theta0, 0.0, theta0};
  double bias = noise.gyro_bias_rad_per_s;
  const double gyro_sigma = noise.gyro_noise_rad_per_s_per_sqrt_Hz / std::sqrt(dt_s);
  const double accel_sigma = noise.accel_noise_m_per_s2_per_sqrt_Hz / std::sqrt(dt_s);
  const double bias_step_sigma = noise.gyro_bias_walk_rad_per_s_per_sqrt_s * std::sqrt(dt_s);
  const double r = noise.lever_arm_m;
  for (int k = 0; k < n; ++k) {
    // Sample k is taken at t = (k + 1) dt, after the joint moved over one step, like the filter's
    // predict+update.
    const double t = static_cast<double>(k) * dt_s;
    s = rk4(plant, s, reference(t), dt_s);
    bias += bias_step_sigma * normal(rng);
    const double thetaddot = derivative(plant, s, reference(t + dt_s))[1];
    run.truth.push_back({s[0], s[1], thetaddot, s[2], bias});
    ImuSample imu;
    imu.gyro_z_rad_per_s = static_cast<float>(s[1] + bias + gyro_sigma * normal(rng));
    imu.accel_x_m_per_s2 =
        static_cast<float>(-kG * std::sin(s[0]) + r * thetaddot + accel_sigma * normal(rng));
    imu.accel_y_m_per_s2 =
        static_cast<float>(kG * std::cos(s[0]) - r * s[1] * s[1] + accel_sigma * normal(rng));
    run.imu.push_back(imu);
  }
  return run;
}

std::vector<double> model_drive(const SimRun& run, const ModelView& view, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> drive;
  drive.reserve(run.truth.size());
  const double wn2 = view.natural_frequency_rad_per_s * view.natural_frequency_rad_per_s;
  for (const TruthSample& s : run.truth)
    drive.push_back(wn2 * (s.command_rad + view.command_noise_rad * normal(rng)));
  return drive;
}

}  // namespace softjoint::estimation::synth
