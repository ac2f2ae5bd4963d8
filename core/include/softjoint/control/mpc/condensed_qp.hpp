#pragma once
// The stage weights of the condensed MPC problem (the states eliminated through the model,
//   x[k] = Ad^k x[0] + sum_{j<k} Ad^(k-1-j) Bd u[j],   k = 1..T,
// leaving a dense QP in the 2T inputs; mpc_solver.hpp builds its Hessian from these weights).

#include <Eigen/Core>

#include "softjoint/control/mpc/mpc_types.hpp"
#include "softjoint/model/joint_model.hpp"

namespace softjoint::control::mpc {

// Diagonal state weight of stage k (1..T), in the state order [thetadot, theta, P_0, P_1].
inline model::StateVector<double> stage_state_weight(const MpcWeights& w, int k, int horizon) {
  model::StateVector<double> q;
  q(model::kThetaDot) = w.velocity_per_rad2_s2;
  q(model::kTheta) = w.angle_per_rad2;
  q(model::kP0) = w.pressure_per_kPa2;
  q(model::kP1) = w.pressure_per_kPa2;
  if (k == horizon) {
    q(model::kThetaDot) += w.terminal_velocity_per_rad2_s2;
    q(model::kTheta) += w.terminal_angle_per_rad2;
    q(model::kP0) += w.terminal_pressure_per_kPa2;
    q(model::kP1) += w.terminal_pressure_per_kPa2;
  }
  return q;
}

}  // namespace softjoint::control::mpc
