#pragma once
// Target pressures P_T0, P_T1 for the MPC's low-weight pressure cost (paper Eq. 14, read with ERRATA.md item
// 5), made consistent with the angle goal so that offset-free control is possible.
//
// The paper:  P_T = M |theta_goal| + P_S;  theta_goal >= 0: P_T0 = P_S, P_T1 = P_T;  else P_T0 = P_T, P_T1 = P_S.
//
// P_S, the stiffness pressure, sets the pressure level and so the stiffness; the inside bladder is lowered so
// that the targets agree with the angle goal. The MPC's cost is Q (theta_goal - theta)^2 + S |P - P_T|^2; at
// rest theta follows the model's plane theta = c + alpha_2 P_0 + alpha_3 P_1, where c = alpha_1 + d holds the
// disturbance estimate d of the offset-free controller (core/joint). If the targets do not lie on the line
// plane(P) = theta_goal, the optimum trades angle against pressure and stops short of the goal by
// S / (S + Q |alpha|^2) of the targets' error (about 6 % with the tuned weights: 0.3 deg for 5 deg). So the
// targets are computed ON that line ("consistent"), for the plane offset c of this very MPC step:
//   theta_bal = c + (alpha_2 + alpha_3) P_S              the angle with both bladders at P_S
//   delta     = theta_goal - theta_bal
//   the bladder whose slope has the opposite sign of delta is lowered by |delta / alpha_i|, the other stays
//   at P_S. This is Eq. 14 with M = 1/alpha_3 (theta_goal above theta_bal) or -1/alpha_2 (below), measured from
//   theta_bal instead of 0: for theta_bal = 0 it is exactly the paper's rule with the model's M.
//   If the lowered bladder would go below P_min it stays at P_min and the other one rises to keep the targets on
//   the line (P_S then no longer sets the outside pressure: the goal needs more difference than P_S leaves);
//   only if that one would pass P_max are the targets clamped and flagged (the goal is beyond the model's reach).
// An explicit M (paper: negative) instead applies Eq. 14 literally for both signs and ignores c; it is kept to
// compare with the paper, and it leaves the offset described above.
//
// A P_S outside its configured range is refused, not clamped: it is an operator or bus command, and silently
// changing the stiffness asked for would hide the mistake.
//
// Templated on Scalar so the MPC can call it in float on the firmware; the parameters are built once, in
// double, by make_stiffness_target_params() and cast.

#include <cmath>

#include "softjoint/model/joint_model.hpp"

namespace softjoint::control {

template <typename Scalar>
struct StiffnessTargetParams {
  // Consistent targets: the model's plane slopes (rad/kPa). Both zero: Eq. 14 with the explicit M below.
  Scalar alpha2_rad_per_kPa = Scalar(0);
  Scalar alpha3_rad_per_kPa = Scalar(0);
  Scalar explicit_slope_kPa_per_rad = Scalar(0);  // M of the literal Eq. 14 (used only without the plane)
  Scalar stiffness_pressure_min_kPa = Scalar(0);  // accepted range of P_S
  Scalar stiffness_pressure_max_kPa = Scalar(0);
  Scalar pressure_min_kPa = Scalar(0);  // bladder limits P_min, P_max the targets are clamped to
  Scalar pressure_max_kPa = Scalar(0);

  bool consistent() const { return alpha2_rad_per_kPa != Scalar(0) && alpha3_rad_per_kPa != Scalar(0); }

  template <typename Other>
  StiffnessTargetParams<Other> cast() const {
    return {static_cast<Other>(alpha2_rad_per_kPa),         static_cast<Other>(alpha3_rad_per_kPa),
            static_cast<Other>(explicit_slope_kPa_per_rad), static_cast<Other>(stiffness_pressure_min_kPa),
            static_cast<Other>(stiffness_pressure_max_kPa), static_cast<Other>(pressure_min_kPa),
            static_cast<Other>(pressure_max_kPa)};
  }
};

// The limits half of the configuration, in the units of the rest of core (kPa gauge).
struct StiffnessLimits {
  double stiffness_pressure_min_kPa = 0.0;
  double stiffness_pressure_max_kPa = 137.9;  // 20 psig, the bladders' rating
  double pressure_min_kPa = 0.0;
  double pressure_max_kPa = 137.9;
};

// The joint's stiffness against the stiffness pressure, K(P_S) = K_0 + K_1 P_S + K_2 P_S^2 (N m/rad), identified by
// tools/sysid with a torque staircase at each P_S of a grid (the local slope d tau / d theta, hysteresis band
// excluded). It is the stiffness with the pressures held: what a contact shorter than the offset-free
// controller's disturbance time constant meets (a sustained torque is a disturbance the loop rejects).
// The pneumatic spring is linear in pressure (paper Eq. 15); the quadratic term takes the cubic spring and the
// hysteresis' pressure dependence. The curve must rise over the whole P_S range (it is inverted).
struct StiffnessCurve {
  double k0_Nm_per_rad = 0.0;
  double k1_Nm_per_rad_per_kPa = 0.0;  // 0 with k2 = 0: no curve identified; stiffness commands are refused
  double k2_Nm_per_rad_per_kPa2 = 0.0;
};

enum class StiffnessCommandStatus {
  kOk,
  kNoCurve,      // no curve, or one that does not rise over the whole P_S range: nothing to invert
  kNonFinite,    // the commanded stiffness is NaN or infinite
  kOutOfRange,   // the P_S it needs lies outside [stiffness_pressure_min, stiffness_pressure_max]
};

const char* to_string(StiffnessCommandStatus status);

// The stiffness range the curve reaches within the P_S limits (N m/rad); false without a curve.
bool stiffness_range(const StiffnessCurve& curve, const StiffnessLimits& limits, double* k_min_Nm_per_rad,
                     double* k_max_Nm_per_rad);

// The P_S whose K(P_S) is the commanded stiffness; *stiffness_pressure_kPa is written only on kOk.
StiffnessCommandStatus stiffness_pressure_for(const StiffnessCurve& curve, const StiffnessLimits& limits,
                                              double stiffness_Nm_per_rad, double* stiffness_pressure_kPa);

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

// Consistent targets on the model's plane (alpha_2, alpha_3 of opposite sign).
StiffnessParamsStatus make_stiffness_target_params(const model::JointParams& joint,
                                                   const StiffnessLimits& limits,
                                                   StiffnessTargetParams<double>* out);
// Explicit M, used for both signs of theta_goal. The joint model is not consulted.
StiffnessParamsStatus make_stiffness_target_params(double slope_kPa_per_rad, const StiffnessLimits& limits,
                                                   StiffnessTargetParams<double>* out);

template <typename Scalar>
StiffnessParamsStatus validate(const StiffnessTargetParams<Scalar>& p) {
  using std::isfinite;
  if (!isfinite(p.alpha2_rad_per_kPa) || !isfinite(p.alpha3_rad_per_kPa) || !isfinite(p.explicit_slope_kPa_per_rad) ||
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
  bool clamped_t0 = false;      // the rule asked for a value outside [P_min, P_max]; it was limited (consistent
  bool clamped_t1 = false;      // targets: the goal is beyond what the plane reaches within the limits)
  bool clamped() const { return clamped_t0 || clamped_t1; }
};

namespace detail {
template <typename Scalar>
Scalar clamp(Scalar v, Scalar lo, Scalar hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}
}  // namespace detail

// The targets for one MPC step. plane_offset_rad is c = alpha_1 + d of the plane the MPC predicts with (ignored
// by the literal Eq. 14). `p` must have passed validate(). On a refusal `*out` is left untouched, so the caller
// keeps the last good targets.
template <typename Scalar>
StiffnessTargetStatus compute_pressure_targets(const StiffnessTargetParams<Scalar>& p, Scalar theta_goal_rad,
                                               Scalar stiffness_pressure_kPa, Scalar plane_offset_rad,
                                               PressureTargets<Scalar>* out) {
  using std::isfinite;
  if (!isfinite(theta_goal_rad) || !isfinite(stiffness_pressure_kPa) || !isfinite(plane_offset_rad)) {
    return StiffnessTargetStatus::kNonFiniteInput;
  }
  if (stiffness_pressure_kPa < p.stiffness_pressure_min_kPa ||
      stiffness_pressure_kPa > p.stiffness_pressure_max_kPa) {
    return StiffnessTargetStatus::kStiffnessPressureOutOfRange;
  }
  const Scalar lo = p.pressure_min_kPa;
  const Scalar hi = p.pressure_max_kPa;
  Scalar t[2];
  if (p.consistent()) {
    const Scalar alpha[2] = {p.alpha2_rad_per_kPa, p.alpha3_rad_per_kPa};
    const Scalar delta = theta_goal_rad - (plane_offset_rad + (alpha[0] + alpha[1]) * stiffness_pressure_kPa);
    // Lowering bladder i by x moves the plane by -alpha_i x: lower the one whose slope opposes delta.
    const int inside = delta * alpha[0] < Scalar(0) ? 0 : 1;
    const int outside = 1 - inside;
    t[outside] = stiffness_pressure_kPa;
    t[inside] = stiffness_pressure_kPa + delta / alpha[inside];
    if (t[inside] < lo) {
      // Keep the targets on the line: the outside bladder takes what the inside one cannot give.
      t[inside] = lo;
      t[outside] = (theta_goal_rad - plane_offset_rad - alpha[inside] * lo) / alpha[outside];
    }
  } else {
    const bool positive = theta_goal_rad >= Scalar(0);
    const Scalar inside = p.explicit_slope_kPa_per_rad * std::abs(theta_goal_rad) + stiffness_pressure_kPa;  // P_T
    t[0] = positive ? stiffness_pressure_kPa : inside;
    t[1] = positive ? inside : stiffness_pressure_kPa;
  }
  PressureTargets<Scalar> r;
  r.clamped_t0 = t[0] < lo || t[0] > hi;
  r.clamped_t1 = t[1] < lo || t[1] > hi;
  r.p_t0_kPa = detail::clamp(t[0], lo, hi);
  r.p_t1_kPa = detail::clamp(t[1], lo, hi);
  *out = r;
  return StiffnessTargetStatus::kOk;
}

}  // namespace softjoint::control
