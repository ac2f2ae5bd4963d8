#pragma once
// The joint's linear state-space model (paper Eqs. 4-11, with the sign corrections of ERRATA.md).
//
// Internal units everywhere in core: rad, rad/s, kPa gauge, N m, s.
// State  x = [thetadot (rad/s), theta (rad), P_0 (kPa), P_1 (kPa)]
// Input  u = [P_D0 (kPa), P_D1 (kPa)]  (desired pressures handed to the inner PID loops)
//
//   I thetaddot + K_d thetadot = K_s (alpha_2 (P_D0 - P_0) + alpha_3 (P_D1 - P_1))   (Eq. 7, corrected)
//   Pdot_i = -a P_i + b P_Di                                                        (Eq. 4)

#include <Eigen/Core>

namespace softjoint::model {

inline constexpr int kStates = 4;
inline constexpr int kInputs = 2;

// Indices into the state vector, so that no code has to remember the order.
enum StateIndex : int { kThetaDot = 0, kTheta = 1, kP0 = 2, kP1 = 3 };

template <typename Scalar>
using StateVector = Eigen::Matrix<Scalar, kStates, 1>;
template <typename Scalar>
using InputVector = Eigen::Matrix<Scalar, kInputs, 1>;
template <typename Scalar>
using StateMatrix = Eigen::Matrix<Scalar, kStates, kStates>;
template <typename Scalar>
using InputMatrix = Eigen::Matrix<Scalar, kStates, kInputs>;

struct JointParams {
  double inertia_kg_m2 = 0.04;              // I
  double damping_Nm_s_per_rad = 1.0;        // K_d
  double stiffness_Nm_per_rad = 20.0;       // K_s of the impedance model tau = K_s (theta_e - theta)
  double alpha1_rad = 0.0;                  // plane offset theta = alpha_1 + alpha_2 P_0 + alpha_3 P_1
  double alpha2_rad_per_kPa = 0.015;        // > 0: bladder 0 bends the joint towards positive theta
  double alpha3_rad_per_kPa = -0.015;       // < 0: bladder 1 bends it towards negative theta
  double pressure_pole_per_s = 10.0;        // a in Pdot = -a P + b P_D
  double pressure_gain_per_s = 10.0;        // b
};

enum class ParamsStatus {
  kOk,
  kNonFinite,
  kNonPositiveInertia,
  kNegativeDamping,
  kNonPositiveStiffness,
  kZeroPressureSlopes,        // alpha_2 = alpha_3 = 0: pressures cannot move the joint
  kSameSignPressureSlopes,    // an antagonistic pair needs sign(alpha_2) = -sign(alpha_3)
  kNonPositivePressurePole,   // a <= 0: the pressure loop model would not be stable
  kNonPositivePressureGain,
};

ParamsStatus validate(const JointParams& params);
const char* to_string(ParamsStatus status);

// Continuous-time model xdot = A x + B u.
struct ContinuousModel {
  StateMatrix<double> A;
  InputMatrix<double> B;
};

// How the torque of the impedance model tau = K_s (theta_e - theta) (Eq. 1) is written.
enum class ModelStructure {
  // The paper's Eq. 7: theta_e from the desired pressures, theta replaced by the plane of the current ones:
  //   I thetaddot + K_d thetadot = K_s (alpha_2 (P_D0 - P_0) + alpha_3 (P_D1 - P_1)).
  // A is singular (theta has a zero column): the model predicts no restoring torque once P = P_D.
  kPaper,
  // theta_e from the current pressures and the measured angle itself (Eqs. 1, 3 and 5 without substitution):
  //   I thetaddot + K_d thetadot = K_s (alpha_2 P_0 + alpha_3 P_1 - (theta - alpha_1)).
  // The state's angle is then theta - alpha_1 (the plane's offset moves to the reference); the joint is a
  // spring-damper pulled towards the pressures' equilibrium angle, as the plant of PLANT.md is.
  kEquilibriumPlane,
};

// Valid only for parameters that passed validate().
ContinuousModel continuous_model(const JointParams& params, ModelStructure structure = ModelStructure::kPaper);

enum class Discretization {
  kTustin,          // bilinear transform, the paper's choice (default)
  kZeroOrderHold,   // exact for piecewise-constant inputs, kept to compare against
};

// Discrete model x[k+1] = Ad x[k] + Bd u[k] at step dt_s.
template <typename Scalar>
struct DiscreteModel {
  StateMatrix<Scalar> Ad;
  InputMatrix<Scalar> Bd;
  Scalar dt_s;

  template <typename Other>
  DiscreteModel<Other> cast() const {
    return DiscreteModel<Other>{Ad.template cast<Other>(), Bd.template cast<Other>(), static_cast<Other>(dt_s)};
  }
  StateVector<Scalar> step(const StateVector<Scalar>& x, const InputVector<Scalar>& u) const {
    return Ad * x + Bd * u;
  }
};

enum class DiscretizeStatus { kOk, kNonPositiveStep, kSingular };

// Discretizes at any dt_s > 0. kSingular is returned if (I - A dt/2) cannot be inverted (a pole at 2/dt).
DiscretizeStatus discretize(const ContinuousModel& model, double dt_s, Discretization method,
                            DiscreteModel<double>* out);

// Rank of the controllability matrix [B, AB, A^2B, A^3B] equals the state dimension, judged by the singular
// values relative to the largest one.
bool is_controllable(const StateMatrix<double>& A, const InputMatrix<double>& B, double relative_tol = 1e-9);

}  // namespace softjoint::model
