#pragma once
// Parameters, references and results of the joint MPC (paper Eqs. 11-14, with ERRATA.md).
//
// The problem solved at every control step, over stages k = 1..T (x[0] is the measured state and cannot be
// influenced, so it carries no cost):
//
//   minimize  sum_k  Q (theta_goal[k] - theta[k])^2 + R thetadot[k]^2
//                  + S (P_0[k] - P_T0[k])^2 + S (P_1[k] - P_T1[k])^2
//                  + W_du |P_D[k-1] - P_D[k-2]|^2                           (optional, off by default)
//                  + terminal weights on stage T                            (optional, off by default)
//                  + rho_theta (max(0, theta[k] - theta_max) + max(0, theta_min - theta[k]))   (exact L1 penalty)
//   subject to x[k+1] = Ad x[k] + Bd u[k]                                   (core/model, discretized at dt)
//              P_min <= P_D[k] <= P_max                                     (hard)
//              |P_D[k] - P_D[k-1]| <= dP_max, P_D[-1] = last applied input  (hard)
//
// The angle limit is soft: the L1 penalty is exact (the solution equals the hard-constrained one whenever that
// one exists and the penalty exceeds the constraint's multipliers) and keeps the problem feasible from any state.

#include <array>

#include "softjoint/model/joint_model.hpp"

namespace softjoint::control::mpc {

// Diagonal weights of the cost, in internal units. Suggested defaults (not given in the paper; tuned on the
// default joint parameters of core/model): they span the five decades between Q and S the issue speaks of.
struct MpcWeights {
  double angle_per_rad2 = 5.0e3;              // Q on (theta_goal - theta)^2
  double velocity_per_rad2_s2 = 1.0;          // R on thetadot^2
  double pressure_per_kPa2 = 0.05;            // S on (P_i - P_Ti)^2, the same for both bladders (paper)
  double input_rate_per_kPa2 = 0.0;           // optional weight on (P_D[k] - P_D[k-1])^2, including k = 0
  double terminal_angle_per_rad2 = 0.0;       // optional, added to Q at stage T
  double terminal_velocity_per_rad2_s2 = 0.0; // optional, added to R at stage T
  double terminal_pressure_per_kPa2 = 0.0;    // optional, added to S at stage T
  // Exact penalty per radian of angle-limit violation per stage. It must exceed the multiplier of the hard
  // constraint; 1e5 / rad is about 10x the largest one seen with the weights above and angle errors up to 2 rad.
  double angle_violation_per_rad = 1.0e5;
};

struct MpcLimits {
  double theta_min_rad = -1.40;       // soft (asymmetric limits allowed, ERRATA item 4)
  double theta_max_rad = 1.40;
  double pressure_min_kPa = 0.0;      // hard, both bladders
  double pressure_max_kPa = 137.9;    // hard: 20 psig
  double pressure_step_max_kPa = 8.0; // hard: |P_D[k] - P_D[k-1]| per MPC step
};

// The default work budget of one solve, in the solver's work units (each an upper estimate of one Cortex-M4F
// instruction at -O2, calibrated by benchmarks/firmware/mpc_icount.cpp): 280 k instructions are half of the
// 3.3 ms MPC period at 168 MHz; the other half belongs to the inner loop and the bus.
inline constexpr int kDefaultWorkBudget = 280000;
// The smallest budget accepted: a solve always prepares, refines the empty or warm set once and finishes.
inline constexpr int kMinimumWorkBudget = 100000;

struct MpcSettings {
  // Cap on the active-set iterations. Each iteration is one dual step: a triangular solve with the factor of the
  // current active set and an O(n^2) update of that factor (n <= 2T active rows). The work budget below is what
  // bounds the time; the cap only bounds the count.
  int max_iterations = 25;
  // Work budget of one solve (units: see kDefaultWorkBudget). Before every piece of work the solver charges its
  // worst-case cost (a function of the active set's size) and stops when the rest would not fit: the solve then
  // returns the better (lower cost) of the current iterate and the previous plan shifted by one stage, both
  // projected onto the hard constraints, and says so (MpcSolution::budget_exhausted). <= 0: no budget.
  int work_budget = kDefaultWorkBudget;
  // A solve counts as converged when the active set repeats and the largest hard-constraint violation of the
  // iterate is below this (scaled units: pressures in (P_max - P_min)/2). <= 0 picks 1e-4 for float and 1e-9
  // for double.
  double tolerance = 0.0;
  // An active row whose pivot in the factor of the active set falls below this fraction of its diagonal counts as
  // linearly dependent on the rows already there (it is then not added; the dual step drops a row instead).
  // <= 0 picks 1e-6 for float and 1e-12 for double.
  double dependent_pivot = 0.0;
  bool warm_start = true;  // start from the previous solution's active set, shifted by one stage
};

enum class ConfigStatus {
  kOk,
  kNonFiniteModel,
  kBadModelStep,           // dt_s <= 0
  kNegativeWeight,
  kAllWeightsZero,         // the problem would have no reason to do anything
  kBadAngleLimits,         // theta_min > theta_max or non-finite
  kBadPressureLimits,      // P_min >= P_max or non-finite
  kBadPressureStep,        // dP_max <= 0 or non-finite
  kBadSettings,            // max_iterations < 1, relaxation outside (0, 2), sigma < 0, ...
  kSingularSystem,         // the condensed Hessian is not positive definite (e.g. all weights on unobservable states)
};

const char* to_string(ConfigStatus status);
ConfigStatus validate(const model::DiscreteModel<double>& model, const MpcWeights& weights,
                      const MpcLimits& limits, const MpcSettings& settings);

enum class SolveStatus {
  kSolved,             // residuals below tolerance
  kIterationCap,       // cap or work budget reached; the returned inputs still satisfy every hard constraint
  kNumericalTrouble,   // NaN/Inf in the inputs or the iterates; the inputs hold P_D[-1] (projected), warm start reset
  kNotConfigured,      // configure() has not succeeded; the inputs hold P_D[-1] (projected)
};

const char* to_string(SolveStatus status);

// Reference of one stage k = 1..T. theta_goal and the pressure targets are constant over a horizon in the paper,
// but the interface takes one per stage so that trajectories need no rewrite.
template <typename Scalar>
struct StageReference {
  Scalar theta_goal_rad;
  Scalar pressure_target0_kPa;   // P_T0
  Scalar pressure_target1_kPa;   // P_T1
};

template <typename Scalar, int T>
using Reference = std::array<StageReference<Scalar>, T>;

template <typename Scalar, int T>
Reference<Scalar, T> constant_reference(Scalar theta_goal_rad, Scalar target0_kPa, Scalar target1_kPa) {
  Reference<Scalar, T> r;
  for (auto& s : r) s = StageReference<Scalar>{theta_goal_rad, target0_kPa, target1_kPa};
  return r;
}

template <typename Scalar, int T>
struct MpcSolution {
  model::InputVector<Scalar> first_input;            // P_D[0], kPa: apply this one
  Eigen::Matrix<Scalar, model::kInputs, T> inputs;   // P_D[0..T-1], kPa, all within the hard constraints
  Eigen::Matrix<Scalar, model::kStates, T + 1> states; // predicted x[0..T] under `inputs` (x[0] = the given state)
  SolveStatus status = SolveStatus::kNotConfigured;
  int iterations = 0;
  Scalar primal_residual = 0;   // scaled units, infinity norm
  Scalar dual_residual = 0;     // scaled units, infinity norm
  Scalar objective = 0;         // the cost above (internal units) of `inputs`, penalty included
  bool previous_input_outside_box = false;  // P_D[-1] was more than dP_max outside [P_min, P_max] (see solver)
  // The work budget ran out (status kIterationCap): `inputs` are the better of the iterate and the previous plan
  // shifted, both feasible for the hard constraints.
  bool budget_exhausted = false;
  bool used_previous_plan = false;  // budget_exhausted and the previous plan, shifted, was the better one
  int work = 0;                     // work units charged by this solve (<= the budget when there is one)
};

}  // namespace softjoint::control::mpc
