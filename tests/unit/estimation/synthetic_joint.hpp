#pragma once
// Synthetic joint motion and IMU data for the estimation tests (test code: it may use the heap).
//
// The "plant" is the controller model's structure reduced to one angle: a pressure-equivalent command p
// follows the reference through the pressure loop's first-order lag (pole a), and the joint follows p as a
// damped second-order system:
//   p'        = a (theta_ref - p)
//   thetaddot = wn^2 (p - theta) - 2 zeta wn thetadot
// integrated by RK4 at the sample rate (the reference is constant over a sample). The IMU sees this motion
// through the axis convention of imu_sample.hpp, with the link acceleration, a drifting gyro bias and white
// noise at the densities of PLANT.md.

#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "softjoint/estimation/imu_sample.hpp"

namespace softjoint::estimation::synth {

struct PlantParams {
  double natural_frequency_rad_per_s = 2.0 * 3.14159265358979323846 * 4.0;  // ~4 Hz joint
  double damping_ratio = 0.5;
  double pressure_pole_per_s = 10.0;
};

struct ImuNoise {
  double gyro_noise_rad_per_s_per_sqrt_Hz = 0.01 * 3.14159265358979323846 / 180.0;
  double gyro_bias_rad_per_s = 3.0 * 3.14159265358979323846 / 180.0;  // "up to a few deg/s"
  double gyro_bias_walk_rad_per_s_per_sqrt_s = 1e-4;
  double accel_noise_m_per_s2_per_sqrt_Hz = 400e-6 * 9.80665;  // PLANT.md's worst case
  double lever_arm_m = 0.3;
};

struct TruthSample {
  double theta_rad;
  double thetadot_rad_per_s;
  double thetaddot_rad_per_s2;
  double command_rad;  // p, the pressure-equivalent command the model's drive is computed from
  double gyro_bias_rad_per_s;
};

struct SimRun {
  double dt_s;
  std::vector<TruthSample> truth;
  std::vector<ImuSample> imu;
};

// theta_ref(t) in rad.
using Reference = std::function<double(double t_s)>;

// 30 deg steps between -60 and 60 deg (the paper's sequence), one every dwell_s.
Reference step_sequence(double dwell_s);
// At rest at 0 until start_s, then amplitude * sin(2 pi f (t - start_s)).
Reference sine(double amplitude_rad, double frequency_Hz, double start_s);

// Simulates n samples at dt_s from rest at theta_ref(0).
SimRun simulate(const PlantParams& plant, const ImuNoise& noise, const Reference& reference, double dt_s,
                int n, std::uint32_t seed);

// The filter's model drive for the truth sample, as a caller would compute it from measured pressures:
// wn_model^2 p, where p is corrupted by the pressure sensors' noise (sigma_p_rad in angle equivalent).
struct ModelView {
  double natural_frequency_rad_per_s;
  double damping_ratio;
  double command_noise_rad;  // per sample, white
};
std::vector<double> model_drive(const SimRun& run, const ModelView& view, std::uint32_t seed);

}  // namespace softjoint::estimation::synth
