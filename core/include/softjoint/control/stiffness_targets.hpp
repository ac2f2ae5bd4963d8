#pragma once
// Target pressures P_T0, P_T1 for the MPC's low-weight pressure cost (paper Eq. 14, read with ERRATA.md item
// 5).
//
//   P_T = M |theta_goal| + P_S
//   theta_goal >= 0:  P_T0 = P_S,  P_T1 = P_T      (bladder 1 is on the inside of the bend)
//   theta_goal <  0:  P_T0 = P_T,  P_T1 = P_S      (bladder 0 is on the inside)
//
// P_S, the stiffness pressure, sets the pressure sum and so the stiffness; M lowers the inside bladder so
// that the targets agree with the angle goal. With the model's steady-state plane theta = alpha_1 + alpha_2
// P_0 + alpha_3 P_1, the default slope is
//   M = 1 / alpha_3 for theta_goal >= 0,   M = -1 / alpha_2 for theta_goal < 0,
// which gives, for either sign and either sign convention of the alphas,
//   plane(P_T0, P_T1) - plane(P_S, P_S) = theta_goal   exactly,
// i.e. the targets move the plane's angle by exactly theta_goal from the balanced point P_0 = P_1 = P_S. They
// lie on theta = theta_goal itself when plane(P_S, P_S) = alpha_1 + (alpha_2 + alpha_3) P_S is zero (alpha_1
// = 0 and alpha_2 = -alpha_3); otherwise they are off by that offset, which the MPC's angle cost (weight Q >>
// S) removes. A wrong M makes the pressure cost fight the angle cost: with |alpha| = 0.015 rad/kPa, 60 deg
// needs P_0 - P_1 of 1.047 / 0.015 = 70 kPa. An explicit M (paper: negative) overrides the default for both
// signs.
//
// The inside target can fall below P_min (for example P_S = 50 kPa and 60 deg asks for -20 kPa); the targets
// are then clamped to [P_min, P_max] and flagged. A P_S outside its configured range is refused, not clamped:
// it is an operator or bus command, and silently changing the stiffness asked for would hide the mistake.
//
// Templated on Scalar so the MPC can call it in float on the firmware; the parameters are built once, in
// double, by make_stiffness_target_params() and cast.

#include <cmath>

#include "softjoint/model/joint_model.hpp"

namespace softjoint::control {

template <typename Scalar>
struct StiffnessTargetParams {
  Scalar slope_positive_kPa_per_rad = Scalar(0);  // M used when theta_goal >= 0
  Scalar slope_negative_kPa_per_rad = Scalar(0);  // M used when theta_goal < 0
  Scalar stiffness_pressure_min_kPa = Scalar(0);  // accepted range of P_S
  Scalar stiffness_pressure_max_kPa = Scalar(0);
  Scalar pressure_min_kPa = Scalar(0);  // bladder limits P_min, P_max the targets are clamped to
  Scalar pressure_max_kPa = Scalar(0);

  template <typename Other>
  StiffnessTargetParams<Other> cast() const {
    return {static_cast<Other>(slope_positive_kPa_per_rad), static_cast<Other>(slope_negative_kPa_per_rad),
            static_cast<Other>(stiffness_pressure_min_kPa), static_cast<Other>(stiffness_pressure_max_kPa),
            static_cast<Other>(pressure_min_kPa),           static_cast<Other>(pressure_max_kPa)};
  }
};

// The limits half of the configuration, in the units of the rest of core (kPa gauge).
struct StiffnessLimits {
  double stiffness_pressure_min_kPa = 0.0;
  double stiffness_pressure_max_kPa = 137.9;  // 20 psig, the bladders' rating
  double pressure_min_kPa = 0.0;
  double pressure_max_kPa = 137.9;
};

enum class StiffnessParamsStatus {
  kOk,
  kInvalidJointModel,    // model::validate() failed; the default M needs alpha_2, alpha_3 of opposite sign
  kNonFinite,            // a limit or the explicit M is NaN or infinite
  kEmptyPressureRange,   // pressure_min_kPa must be < pressure_max_kPa
  kEmptyStiffnessRange,  // stiffness_pressure_min_kPa must be <= stiffness_pressure_max_kPa
  kStiffnessRangeOutsideLimits,  // the P_S range must lie within [pressure_min, pressure_max]
};

enum class StiffnessTargetStatus {
  kOk,
  kNonFiniteInput,               // theta_goal or P_S is NaN or infinite
  kStiffnessPressureOutOfRange,  // P_S outside [stiffness_pressure_min, stiffness_pressure_max]
};

const char* to_string(StiffnessParamsStatus status);
const char* to_string(StiffnessTargetStatus status);

// Default M from the model's plane: 1/alpha_3 for theta_goal >= 0 and -1/alpha_2 for theta_goal < 0.
StiffnessParamsStatus make_stiffness_target_params(const model::JointParams& joint,
                                                   const StiffnessLimits& limits,
                                                   StiffnessTargetParams<double>* out);
// Explicit M, used for both signs of theta_goal. The joint model is not consulted.
StiffnessParamsStatus make_stiffness_target_params(double slope_kPa_per_rad, const StiffnessLimits& limits,
                                                   StiffnessTargetParams<double>* out);

template <typename Scalar>
StiffnessParamsStatus validate(const StiffnessTargetParams<Scalar>& p) {
  using std::isfinite;
  if (!isfinite(p.slope_positive_kPa_per_rad) || !isfinite(p.slope_negative_kPa_per_rad) ||
      !isfinite(p.stiffness_pressure_min_kPa) || !isfinite(p.stiffness_pressure_max_kPa) ||
      !isfinite(p.pressure_min_kPa) || !isfinite(p.pressure_max_kPa)) {
    return StiffnessParamsStatus::kNonFinite;
  }
  if (!(p.pressure_min_kPa < p.pressure_max_kPa)) return StiffnessParamsStatus::kEmptyPressureRange;
  if (!(p.stiffness_pressure_min_kPa <= p.stiffness_pressure_max_kPa)) {
    return StiffnessParamsStatus::kEmptyStiffnessRange;
  }
  if (p.stiffness_pressure_min_kPa < p.pressure_min_kPa ||
      p.stiffness_pressure_max_kPa > p.pressure_max_kPa) {
    return StiffnessParamsStatus::kStiffnessRangeOutsideLimits;
  }
  return StiffnessParamsStatus::kOk;
}

template <typename Scalar>
struct PressureTargets {
  Scalar p_t0_kPa = Scalar(0);  // target of bladder 0
  Scalar p_t1_kPa = Scalar(0);  // target of bladder 1
  bool clamped_t0 = false;      // Eq. 14 asked for a value outside [P_min, P_max]; it was limited
  bool clamped_t1 = false;
  bool clamped() const { return clamped_t0 || clamped_t1; }
};

// Eq. 14. `p` must have passed validate(). On a refusal `*out` is left untouched, so the caller keeps the
// last good targets.
template <typename Scalar>
StiffnessTargetStatus compute_pressure_targets(const StiffnessTargetParams<Scalar>& p, Scalar theta_goal_rad,
                                               Scalar stiffness_pressure_kPa, PressureTargets<Scalar>* out) {
  using std::isfinite;
  if (!isfinite(theta_goal_rad) || !isfinite(stiffness_pressure_kPa)) {
    return StiffnessTargetStatus::kNonFiniteInput;
  }
  if (stiffness_pressure_kPa < p.stiffness_pressure_min_kPa ||
      stiffness_pressure_kPa > p.stiffness_pressure_max_kPa) {
    return StiffnessTargetStatus::kStiffnessPressureOutOfRange;
  }
  const bool positive = theta_goal_rad >= Scalar(0);
  const Scalar slope = positive ? p.slope_positive_kPa_per_rad : p.slope_negative_kPa_per_rad;
  const Scalar inside = slope * std::abs(theta_goal_rad) + stiffness_pressure_kPa;  // P_T
  const Scalar t0 = positive ? stiffness_pressure_kPa : inside;
  const Scalar t1 = positive ? inside : stiffness_pressure_kPa;

  PressureTargets<Scalar> r;
  r.clamped_t0 = t0 < p.pressure_min_kPa || t0 > p.pressure_max_kPa;
  r.clamped_t1 = t1 < p.pressure_min_kPa || t1 > p.pressure_max_kPa;
  r.p_t0_kPa =
      t0 < p.pressure_min_kPa ? p.pressure_min_kPa : (t0 > p.pressure_max_kPa ? p.pressure_max_kPa : t0);
  r.p_t1_kPa =
      t1 < p.pressure_min_kPa ? p.pressure_min_kPa : (t1 > p.pressure_max_kPa ? p.pressure_max_kPa : t1);
  *out = r;
  return StiffnessTargetStatus::kOk;
}

}  // namespace softjoint::control
