#pragma once
// The 2-state MPC of the earlier work on this joint (Best et al., the paper's ref. [2]), the baseline that
// Table I compares against. A reconstruction from the paper's description, since [2]'s code is not public:
//
//   states [thetadot, theta], input theta_e (the equilibrium angle the pressures should hold),
//   I thetaddot + K_d thetadot = K_s (theta_e - theta)                               (Eqs. 1 and 3)
//   minimize  sum_{k=1..T} Q (theta_goal - theta[k])^2 + R thetadot[k]^2 + W (theta_e[k-1] - theta_goal)^2
//   subject to theta_min <= theta_e <= theta_max,  |theta_e[k] - theta_e[k-1]| <= step_max  (theta_e[-1] the last one)
//
// and the pressures come from the steady-state map at the stiffness pressure: both bladders share P_S and split
// the difference that the plane theta = alpha_1 + alpha_2 P_0 + alpha_3 P_1 needs for theta_e
// (pressures_for_equilibrium_angle()). The pressure dynamics are not in the model, which is the point of the
// comparison: the 4-state MPC knows that the bladders take ~0.1 s to follow.
//
// Solver: the condensed QP in the T inputs, by ADMM with its linear system inverted once at configure time
// (the same splitting as the 4-state solver), a fixed iteration cap, and a final sequential clamping that makes
// every returned input satisfy the box and the rate limit. Fixed memory, no heap.

#include <Eigen/Core>
#include <array>
#include <cmath>

#include "softjoint/model/joint_model.hpp"

namespace softjoint::control::baseline {

struct TwoStateWeights {
  double angle_per_rad2 = 5.0e3;        // Q
  double velocity_per_rad2_s2 = 50.0;   // R: damps the pressure lag the model does not know
  double input_per_rad2 = 500.0;        // W: keeps theta_e near the goal when the angle terms are flat
};

struct TwoStateLimits {
  double theta_min_rad = -1.309;    // box on theta_e
  double theta_max_rad = 1.309;
  double step_max_rad = 0.05;       // |theta_e[k] - theta_e[k-1]| per MPC step
};

struct TwoStateSettings {
  int max_iterations = 30;
  double rho = 0.1;          // ADMM step on the constraint rows (the cost is scaled to unit Hessian diagonal)
  double sigma = 1.0e-6;
  double relaxation = 1.6;
};

enum class TwoStateConfigStatus {
  kOk,
  kInvalidJointModel,
  kBadStep,          // dt_s <= 0 or not finite
  kBadWeights,       // negative or non-finite, or Q and W both zero
  kBadLimits,        // empty box, step_max <= 0, non-finite
  kBadSettings,      // max_iterations < 1, rho <= 0, sigma < 0, relaxation outside (0, 2)
  kSingular,         // the discretization or the ADMM system failed
};

const char* to_string(TwoStateConfigStatus status);

struct PressurePair {
  float p_d0_kPa = 0.0f;
  float p_d1_kPa = 0.0f;
};

// The antagonistic split around P_S that puts the plane at theta_e: P_D0 = P_S + d, P_D1 = P_S - d with
// alpha_1 + alpha_2 P_D0 + alpha_3 P_D1 = theta_e, then clamped to [p_min, p_max].
PressurePair pressures_for_equilibrium_angle(const model::JointParams& joint, float theta_e_rad,
                                             float stiffness_pressure_kPa, float p_min_kPa, float p_max_kPa);

template <typename Scalar, int T>
struct TwoStateSolution {
  Scalar first_input_rad = 0;                 // theta_e[0]
  Eigen::Matrix<Scalar, T, 1> inputs;         // theta_e[0..T-1], within the box and the rate limit
  int iterations = 0;
  Scalar primal_residual = 0;                 // scaled units, infinity norm
};

template <typename Scalar, int T = 20>
class TwoStateMpc {
 public:
  using Vec = Eigen::Matrix<Scalar, T, 1>;

  // The checks of configure() without building anything (a failed configure() leaves the solver unconfigured;
  // callers that must keep a running solver intact check first).
  static TwoStateConfigStatus validate(const model::JointParams& joint, double dt_s, const TwoStateWeights& w,
                                       const TwoStateLimits& l, const TwoStateSettings& s);
  TwoStateConfigStatus configure(const model::JointParams& joint, double dt_s, const TwoStateWeights& w,
                                 const TwoStateLimits& l, const TwoStateSettings& s);

  // One MPC step from the measured angle and rate; previous_input is theta_e[-1], the input applied last.
  const TwoStateSolution<Scalar, T>& solve(Scalar theta_rad, Scalar thetadot_rad_per_s, Scalar previous_input_rad,
                                           Scalar theta_goal_rad);
  bool configured() const { return configured_; }
  void reset_warm_start() { warm_ = false; }

 private:
  using Mat = Eigen::Matrix<Scalar, T, T>;
  using Rows = Eigen::Matrix<Scalar, 2 * T, 1>;

  bool configured_ = false;
  bool warm_ = false;
  int max_iterations_ = 1;
  Scalar rho_ = 0, sigma_ = 0, relaxation_ = 0;
  Scalar q_ = 0, r_ = 0, w_ = 0, cost_scale_ = 1;
  Scalar theta_min_ = 0, theta_max_ = 0, step_max_ = 0;
  Eigen::Matrix<Scalar, 2, 2> ad_;
  // Stage angle and rate as linear maps of the inputs (lower-triangular Toeplitz): their generators, the
  // theta and thetadot rows of Ad^m Bd, m = 0..T-1.
  std::array<Scalar, T> impulse_theta_{}, impulse_rate_{};
  Eigen::Matrix<Scalar, T, 2> free_theta_, free_rate_;  // their dependence on x0 = [thetadot, theta]
  Mat system_inverse_;         // (H + sigma I + rho A'A)^-1, A = [I; D], H scaled
  Vec u_;
  Rows z_, y_;
  TwoStateSolution<Scalar, T> solution_;
};

}  // namespace softjoint::control::baseline
