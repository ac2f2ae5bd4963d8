#pragma once
// The closed-loop scenario of issue 3, shared by the MPC tests and benchmarks: the paper's step sequence
// (-60, -30, 0, 30, 60, 30, 0, -30, -60 deg, 2 s each) with the discrete model itself as the plant.
//
// Joint parameters: I = 0.04, K_d = 1.0, K_s = 25 N m/rad, alpha2 = 0.015, alpha3 = -0.015 rad/kPa,
// a = b = 10 1/s. These are stand-ins until the joint is identified.
// Pressure targets follow paper Eq. 14 with P_S = 90 kPa and M = -1 / alpha2 (so that the targets are the
// steady state of the goal angle on the plane theta = alpha2 P_0 + alpha3 P_1).

#include <cmath>
#include <random>
#include <vector>

#include "softjoint/control/mpc/mpc_types.hpp"
#include "softjoint/model/joint_model.hpp"

namespace softjoint::mpc_test {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kStiffnessPressure_kPa = 90.0;

inline model::JointParams scenario_params() {
  model::JointParams p;
  p.inertia_kg_m2 = 0.04;
  p.damping_Nm_s_per_rad = 1.0;
  p.stiffness_Nm_per_rad = 25.0;
  p.alpha1_rad = 0.0;
  p.alpha2_rad_per_kPa = 0.015;
  p.alpha3_rad_per_kPa = -0.015;
  p.pressure_pole_per_s = 10.0;
  p.pressure_gain_per_s = 10.0;
  return p;
}

inline model::DiscreteModel<double> scenario_model(double dt_s) {
  model::DiscreteModel<double> d;
  (void)model::discretize(model::continuous_model(scenario_params()), dt_s, model::Discretization::kTustin, &d);
  return d;
}

// Paper Eq. 14: the bladder on the inside of the bend gets P_T = M |theta_goal| + P_S, the other P_S.
inline control::mpc::StageReference<double> pressure_targets(double theta_goal_rad, double p_s_kPa) {
  const double m_kPa_per_rad = -1.0 / scenario_params().alpha2_rad_per_kPa;
  const double p_t = m_kPa_per_rad * std::abs(theta_goal_rad) + p_s_kPa;
  if (theta_goal_rad >= 0.0) return {theta_goal_rad, p_s_kPa, p_t};
  return {theta_goal_rad, p_t, p_s_kPa};
}

inline std::vector<double> step_sequence_rad() {
  const double deg[] = {-60, -30, 0, 30, 60, 30, 0, -30, -60};
  std::vector<double> out;
  for (double d : deg) out.push_back(d * kPi / 180.0);
  return out;
}

// Goal angle at sample n of a run with `seconds_per_step` per step.
inline double goal_at(int n, double dt_s, double seconds_per_step) {
  static const std::vector<double> steps = step_sequence_rad();
  const int per_step = static_cast<int>(std::lround(seconds_per_step / dt_s));
  const size_t i = static_cast<size_t>(n / per_step);
  return steps[i < steps.size() ? i : steps.size() - 1];
}

inline int scenario_samples(double dt_s, double seconds_per_step) {
  return static_cast<int>(std::lround(seconds_per_step / dt_s)) * static_cast<int>(step_sequence_rad().size());
}

// Runs the closed loop: policy(x, u_prev, goal) -> u (2-vector, kPa). Returns the integrated absolute angle
// error (rad s). The plant starts at rest at the first goal's steady state.
template <typename Policy>
double run_closed_loop(double dt_s, double seconds_per_step, Policy&& policy) {
  const model::DiscreteModel<double> plant = scenario_model(dt_s);
  const int n = scenario_samples(dt_s, seconds_per_step);
  const auto start = pressure_targets(goal_at(0, dt_s, seconds_per_step), kStiffnessPressure_kPa);
  model::StateVector<double> x;
  x << 0.0, start.theta_goal_rad, start.pressure_target0_kPa, start.pressure_target1_kPa;
  model::InputVector<double> u(start.pressure_target0_kPa, start.pressure_target1_kPa);
  double iae = 0.0;
  for (int k = 0; k < n; ++k) {
    const double goal = goal_at(k, dt_s, seconds_per_step);
    u = policy(x, u, goal);
    x = plant.step(x, u);
    iae += std::abs(goal - x(model::kTheta)) * dt_s;
  }
  return iae;
}

}  // namespace softjoint::mpc_test
