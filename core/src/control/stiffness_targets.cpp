#include "softjoint/control/stiffness_targets.hpp"

#include <cmath>

namespace softjoint::control {
namespace {

StiffnessTargetParams<double> with_limits(const StiffnessLimits& limits) {
  StiffnessTargetParams<double> p;
  p.stiffness_pressure_min_kPa = limits.stiffness_pressure_min_kPa;
  p.stiffness_pressure_max_kPa = limits.stiffness_pressure_max_kPa;
  p.pressure_min_kPa = limits.pressure_min_kPa;
  p.pressure_max_kPa = limits.pressure_max_kPa;
  return p;
}

}  // namespace

StiffnessParamsStatus make_stiffness_target_params(const model::JointParams& joint,
                                                   const StiffnessLimits& limits,
                                                   StiffnessTargetParams<double>* out) {
  // validate() guarantees alpha_2 and alpha_3 are finite, non-zero and of opposite sign.
  if (model::validate(joint) != model::ParamsStatus::kOk) return StiffnessParamsStatus::kInvalidJointModel;
  StiffnessTargetParams<double> p = with_limits(limits);
  p.alpha2_rad_per_kPa = joint.alpha2_rad_per_kPa;
  p.alpha3_rad_per_kPa = joint.alpha3_rad_per_kPa;
  const StiffnessParamsStatus status = validate(p);
  if (status == StiffnessParamsStatus::kOk) *out = p;
  return status;
}

StiffnessParamsStatus make_stiffness_target_params(double slope_kPa_per_rad, const StiffnessLimits& limits,
                                                   StiffnessTargetParams<double>* out) {
  StiffnessTargetParams<double> p = with_limits(limits);
  p.explicit_slope_kPa_per_rad = slope_kPa_per_rad;
  const StiffnessParamsStatus status = validate(p);
  if (status == StiffnessParamsStatus::kOk) *out = p;
  return status;
}

const char* to_string(StiffnessCommandStatus status) {
  switch (status) {
    case StiffnessCommandStatus::kOk:
      return "ok";
    case StiffnessCommandStatus::kNoCurve:
      return "no identified stiffness curve, or one that does not rise over the P_S range";
    case StiffnessCommandStatus::kNonFinite:
      return "the commanded stiffness is NaN or infinite";
    case StiffnessCommandStatus::kOutOfRange:
      return "the commanded stiffness needs a P_S outside its configured range";
  }
  return "unknown";
}

namespace {
double curve_at(const StiffnessCurve& c, double ps) {
  return c.k0_Nm_per_rad + ps * (c.k1_Nm_per_rad_per_kPa + ps * c.k2_Nm_per_rad_per_kPa2);
}
double slope_at(const StiffnessCurve& c, double ps) { return c.k1_Nm_per_rad_per_kPa + 2.0 * c.k2_Nm_per_rad_per_kPa2 * ps; }
}  // namespace

bool stiffness_range(const StiffnessCurve& curve, const StiffnessLimits& limits, double* k_min_Nm_per_rad,
                     double* k_max_Nm_per_rad) {
  if (!std::isfinite(curve.k0_Nm_per_rad) || !std::isfinite(curve.k1_Nm_per_rad_per_kPa) ||
      !std::isfinite(curve.k2_Nm_per_rad_per_kPa2)) {
    return false;
  }
  // The slope is linear in P_S: positive at both ends means positive throughout, so the curve can be inverted.
  if (!(slope_at(curve, limits.stiffness_pressure_min_kPa) > 0.0) ||
      !(slope_at(curve, limits.stiffness_pressure_max_kPa) > 0.0)) {
    return false;
  }
  *k_min_Nm_per_rad = curve_at(curve, limits.stiffness_pressure_min_kPa);
  *k_max_Nm_per_rad = curve_at(curve, limits.stiffness_pressure_max_kPa);
  return true;
}

StiffnessCommandStatus stiffness_pressure_for(const StiffnessCurve& curve, const StiffnessLimits& limits,
                                              double stiffness_Nm_per_rad, double* stiffness_pressure_kPa) {
  double k_min = 0.0, k_max = 0.0;
  if (!stiffness_range(curve, limits, &k_min, &k_max)) return StiffnessCommandStatus::kNoCurve;
  if (!std::isfinite(stiffness_Nm_per_rad)) return StiffnessCommandStatus::kNonFinite;
  if (stiffness_Nm_per_rad < k_min || stiffness_Nm_per_rad > k_max) return StiffnessCommandStatus::kOutOfRange;
  // k2 P^2 + k1 P + k0 - K = 0 on the rising branch, in the form that stays exact as k2 -> 0.
  const double dk = stiffness_Nm_per_rad - curve.k0_Nm_per_rad;
  const double disc = curve.k1_Nm_per_rad_per_kPa * curve.k1_Nm_per_rad_per_kPa + 4.0 * curve.k2_Nm_per_rad_per_kPa2 * dk;
  const double ps = 2.0 * dk / (curve.k1_Nm_per_rad_per_kPa + std::sqrt(disc > 0.0 ? disc : 0.0));
  // Rounding at the ends of the range must not push P_S outside it.
  *stiffness_pressure_kPa = ps < limits.stiffness_pressure_min_kPa
                                ? limits.stiffness_pressure_min_kPa
                                : (ps > limits.stiffness_pressure_max_kPa ? limits.stiffness_pressure_max_kPa : ps);
  return StiffnessCommandStatus::kOk;
}

const char* to_string(StiffnessParamsStatus status) {
  switch (status) {
    case StiffnessParamsStatus::kOk:
      return "ok";
    case StiffnessParamsStatus::kInvalidJointModel:
      return "joint model parameters are invalid (see model::validate)";
    case StiffnessParamsStatus::kNonFinite:
      return "a pressure limit or the slope M is NaN or infinite";
    case StiffnessParamsStatus::kEmptyPressureRange:
      return "pressure_min_kPa must be < pressure_max_kPa";
    case StiffnessParamsStatus::kEmptyStiffnessRange:
      return "stiffness_pressure_min_kPa must be <= stiffness_pressure_max_kPa";
    case StiffnessParamsStatus::kStiffnessRangeOutsideLimits:
      return "the P_S range must lie within [pressure_min_kPa, pressure_max_kPa]";
  }
  return "unknown";
}

const char* to_string(StiffnessTargetStatus status) {
  switch (status) {
    case StiffnessTargetStatus::kOk:
      return "ok";
    case StiffnessTargetStatus::kNonFiniteInput:
      return "theta_goal, P_S or the plane offset is NaN or infinite";
    case StiffnessTargetStatus::kStiffnessPressureOutOfRange:
      return "P_S is outside its configured range; refused, not clamped";
  }
  return "unknown";
}

// Both precisions are compiled in every build so the template is checked with the project's warnings.
template StiffnessTargetStatus compute_pressure_targets<float>(const StiffnessTargetParams<float>&, float,
                                                               float, float, PressureTargets<float>*);
template StiffnessTargetStatus compute_pressure_targets<double>(const StiffnessTargetParams<double>&, double,
                                                                double, double, PressureTargets<double>*);

}  // namespace softjoint::control
