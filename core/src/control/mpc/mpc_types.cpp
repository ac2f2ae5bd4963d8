#include "softjoint/control/mpc/mpc_types.hpp"

#include <cmath>

namespace softjoint::control::mpc {

const char* to_string(ConfigStatus status) {
  switch (status) {
    case ConfigStatus::kOk: return "ok";
    case ConfigStatus::kNonFiniteModel: return "the discrete model has a NaN or infinite entry";
    case ConfigStatus::kBadModelStep: return "the discrete model's dt_s must be > 0";
    case ConfigStatus::kNegativeWeight: return "every weight must be finite and >= 0";
    case ConfigStatus::kAllWeightsZero: return "the angle, velocity and pressure weights are all zero";
    case ConfigStatus::kBadAngleLimits: return "theta_min_rad must be <= theta_max_rad (both finite)";
    case ConfigStatus::kBadPressureLimits: return "pressure_min_kPa must be < pressure_max_kPa (both finite)";
    case ConfigStatus::kBadPressureStep: return "pressure_step_max_kPa must be finite and > 0";
    case ConfigStatus::kBadSettings:
      return "settings: max_iterations must be >= 1, tolerance and dependent_pivot finite, work_budget <= 0 or "
             ">= kMinimumWorkBudget";
    case ConfigStatus::kSingularSystem: return "the condensed Hessian is not positive definite";
  }
  return "unknown";
}

const char* to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::kSolved: return "solved";
    case SolveStatus::kIterationCap: return "iteration cap reached (inputs feasible)";
    case SolveStatus::kNumericalTrouble: return "numerical trouble (holding the previous input)";
    case SolveStatus::kNotConfigured: return "not configured";
  }
  return "unknown";
}

ConfigStatus validate(const model::DiscreteModel<double>& model, const MpcWeights& w, const MpcLimits& l,
                      const MpcSettings& s) {
  if (!model.Ad.allFinite() || !model.Bd.allFinite() || !std::isfinite(model.dt_s)) {
    return ConfigStatus::kNonFiniteModel;
  }
  if (!(model.dt_s > 0.0)) return ConfigStatus::kBadModelStep;
  const double weights[] = {w.angle_per_rad2,          w.velocity_per_rad2_s2,         w.pressure_per_kPa2,
                            w.input_rate_per_kPa2,     w.terminal_angle_per_rad2,      w.terminal_velocity_per_rad2_s2,
                            w.terminal_pressure_per_kPa2, w.angle_violation_per_rad};
  for (double v : weights) {
    if (!std::isfinite(v) || v < 0.0) return ConfigStatus::kNegativeWeight;
  }
  if (w.angle_per_rad2 + w.velocity_per_rad2_s2 + w.pressure_per_kPa2 + w.terminal_angle_per_rad2 +
          w.terminal_velocity_per_rad2_s2 + w.terminal_pressure_per_kPa2 <=
      0.0) {
    return ConfigStatus::kAllWeightsZero;
  }
  if (!std::isfinite(l.theta_min_rad) || !std::isfinite(l.theta_max_rad) || l.theta_min_rad > l.theta_max_rad) {
    return ConfigStatus::kBadAngleLimits;
  }
  if (!std::isfinite(l.pressure_min_kPa) || !std::isfinite(l.pressure_max_kPa) ||
      !(l.pressure_min_kPa < l.pressure_max_kPa)) {
    return ConfigStatus::kBadPressureLimits;
  }
  if (!std::isfinite(l.pressure_step_max_kPa) || !(l.pressure_step_max_kPa > 0.0)) {
    return ConfigStatus::kBadPressureStep;
  }
  if (s.max_iterations < 1 || !std::isfinite(s.tolerance) || !std::isfinite(s.dependent_pivot) ||
      (s.work_budget > 0 && s.work_budget < kMinimumWorkBudget)) {
    return ConfigStatus::kBadSettings;
  }
  return ConfigStatus::kOk;
}

}  // namespace softjoint::control::mpc
