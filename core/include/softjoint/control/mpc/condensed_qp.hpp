#pragma once
// Condensing of the MPC problem: the states are eliminated through the model, leaving a dense QP in the 2T
// inputs alone. With 2 inputs x 20 stages that is 40 variables, small enough that a dense precomputed system
// beats any sparse machinery (measured: see benchmarks/).
//
//   x[k] = Ad^k x[0] + sum_{j<k} Ad^(k-1-j) Bd u[j],   k = 1..T
//
// Built once, in double, at configure time. Only the state-independent parts live here: the Hessian and the
// map from inputs to predicted angles. The parts that depend on x[0] and the reference are computed per solve
// by a backward (adjoint) recursion in the solver, which costs O(T) instead of a dense product.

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

template <int T>
struct CondensedQp {
  static constexpr int kN = model::kInputs * T;
  // 1/2 u' H u + ... with u in kPa: H = 2 (sum_k Gamma_k' W_k Gamma_k + W_du D' D), the factor 2 because the
  // cost is written without the customary 1/2.
  Eigen::Matrix<double, kN, kN> hessian;
  // theta[k] = theta_free[k] + angle_map.row(k-1) u
  Eigen::Matrix<double, T, kN> angle_map;
};

// Fills `out` for the model and weights (which must be valid).
template <int T>
void build_condensed_qp(const model::DiscreteModel<double>& m, const MpcWeights& w, CondensedQp<T>* out) {
  constexpr int kNx = model::kStates;
  constexpr int kNu = model::kInputs;
  // Impulse responses Ad^i Bd, i = 0..T-1: the effect of u[j] on x[j + 1 + i].
  Eigen::Matrix<double, kNx, kNu * T> impulse;
  impulse.template block<kNx, kNu>(0, 0) = m.Bd;
  for (int i = 1; i < T; ++i) {
    impulse.template block<kNx, kNu>(0, kNu * i) = m.Ad * impulse.template block<kNx, kNu>(0, kNu * (i - 1));
  }
  out->hessian.setZero();
  out->angle_map.setZero();
  for (int k = 1; k <= T; ++k) {
    const model::StateVector<double> q = stage_state_weight(w, k, T);
    for (int i = 0; i < k; ++i) {
      const Eigen::Matrix<double, kNx, kNu> gi = impulse.template block<kNx, kNu>(0, kNu * (k - 1 - i));
      out->angle_map.template block<1, kNu>(k - 1, kNu * i) = gi.row(model::kTheta);
      for (int j = 0; j < k; ++j) {
        const Eigen::Matrix<double, kNx, kNu> gj = impulse.template block<kNx, kNu>(0, kNu * (k - 1 - j));
        out->hessian.template block<kNu, kNu>(kNu * i, kNu * j) += 2.0 * gi.transpose() * q.asDiagonal() * gj;
      }
    }
  }
  // Input-rate weight: sum_k W_du |u[k] - u[k-1]|^2 with u[-1] fixed, i.e. 2 W_du D'D with D the first-difference
  // operator (its first block row is u[0] alone; the u[-1] part is linear and handled per solve).
  if (w.input_rate_per_kPa2 > 0.0) {
    const double c = 2.0 * w.input_rate_per_kPa2;
    for (int k = 0; k < T; ++k) {
      for (int c_in = 0; c_in < kNu; ++c_in) {
        const int i = kNu * k + c_in;
        out->hessian(i, i) += (k + 1 < T) ? 2.0 * c : c;
        if (k + 1 < T) {
          out->hessian(i, i + kNu) -= c;
          out->hessian(i + kNu, i) -= c;
        }
      }
    }
  }
}

}  // namespace softjoint::control::mpc
