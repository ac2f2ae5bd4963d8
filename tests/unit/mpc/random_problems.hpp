#pragma once
// Random MPC instances for the accuracy tests: random states, goals, stiffness pressures and previous inputs,
// with the angle limits loose, tight (active) or impossible to meet (the state is already far beyond them and
// moving away), the previous input sometimes outside the pressure box, and sometimes the optional weights on.

#include <random>

#include "mpc_scenario.hpp"
#include "reference_qp.hpp"

namespace softjoint::mpc_test {

enum class LimitCase { kLoose, kTight, kInfeasible };

inline Problem random_problem(std::mt19937& rng, double dt_s, int horizon, LimitCase* which = nullptr) {
  auto uni = [&rng](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  Problem p;
  p.model = scenario_model(dt_s);
  p.horizon = horizon;
  p.x0 << uni(-4.0, 4.0), uni(-1.3, 1.3), uni(0.0, 138.0), uni(0.0, 138.0);
  const double goal = uni(-1.3, 1.3);
  const double p_s = uni(40.0, 130.0);
  p.reference.assign(static_cast<size_t>(horizon), pressure_targets(goal, p_s));
  p.limits.pressure_step_max_kPa = uni(2.0, 15.0);
  const double r = uni(0.0, 1.0);
  if (r < 0.1) {
    // Outside the box, but within one step of it (further out, the first input is pinned to the box edge and
    // the QP has no interior, which the reference's interior point method cannot certify; that case is tested
    // separately for hard-constraint satisfaction).
    const double dp = p.limits.pressure_step_max_kPa;
    p.previous_input << -uni(0.0, 0.9) * dp, p.limits.pressure_max_kPa + uni(0.0, 0.9) * dp;
  } else {
    p.previous_input << uni(0.0, 137.9), uni(0.0, 137.9);
  }
  const double c = uni(0.0, 1.0);
  LimitCase lc = LimitCase::kLoose;
  if (c < 0.4) {
    lc = LimitCase::kTight;
    // Asymmetric limits close to the state, so that the goal or the motion hits them.
    const double theta = p.x0(model::kTheta);
    p.limits.theta_min_rad = theta - uni(0.0, 0.3);
    p.limits.theta_max_rad = theta + uni(0.0, 0.3);
  } else if (c < 0.6) {
    lc = LimitCase::kInfeasible;
    // Far beyond the upper limit and moving away: no input can satisfy it over the horizon.
    p.x0(model::kTheta) = uni(0.8, 1.3);
    p.x0(model::kThetaDot) = uni(2.0, 6.0);
    p.limits.theta_min_rad = -1.0;
    p.limits.theta_max_rad = p.x0(model::kTheta) - uni(0.2, 0.5);
  }
  if (uni(0.0, 1.0) < 0.2) {
    p.weights.input_rate_per_kPa2 = uni(0.0, 0.5);
    p.weights.terminal_angle_per_rad2 = uni(0.0, 2e4);
    p.weights.terminal_pressure_per_kPa2 = uni(0.0, 0.5);
  }
  if (which != nullptr) *which = lc;
  return p;
}

}  // namespace softjoint::mpc_test
