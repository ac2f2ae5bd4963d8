#include "softjoint/control/stiffness_targets.hpp"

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
