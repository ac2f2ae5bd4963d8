// JointController: configuration and operator commands. Not on the 1 kHz path: the firmware builds this file
// for size, the tick (joint_controller.cpp) for speed.
#include "softjoint/joint/joint_controller.hpp"

#include <cmath>
#include <limits>

#include "softjoint/joint/firmware_limits.hpp"

namespace softjoint::joint {
namespace {

// The smallest float f with double(f) >= v (+inf above the float range and for NaN, -max below it). For a
// float x, x < f exactly when double(x) < v: the floats below f all convert below v, the others at or above it
// (and NaN is below neither).
float float_at_or_above(double v) {
  constexpr float kMax = std::numeric_limits<float>::max();
  if (!(v <= static_cast<double>(kMax))) return std::numeric_limits<float>::infinity();
  if (v < -static_cast<double>(kMax)) return -kMax;  // a cast there would be undefined
  float f = static_cast<float>(v);
  if (static_cast<double>(f) < v) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

bool limits_within_firmware(const ControllerConfig& c) {
  const auto& l = c.mpc_limits;
  const double max_pressure_kPa = static_cast<double>(FirmwareLimits::kMaxPressure_kPa);
  const double max_angle_rad = static_cast<double>(FirmwareLimits::kMaxAbsAngle_rad);
  return l.pressure_min_kPa >= 0.0 && l.pressure_max_kPa <= max_pressure_kPa && l.theta_min_rad >= -max_angle_rad &&
         l.theta_max_rad <= max_angle_rad && c.stiffness_limits.pressure_max_kPa <= max_pressure_kPa &&
         c.stiffness_limits.pressure_min_kPa >= 0.0;
}

// value limited to [lo, hi]; NaN becomes lo.
float clamped(float value, double lo, double hi) {
  const float l = static_cast<float>(lo), h = static_cast<float>(hi);
  if (!(value >= l)) return l;
  return value > h ? h : value;
}

// value clamped into [lo, hi] (lo <= hi) as the float nearest it that lies inside (a plain cast may round out).
float float_within(double value, double lo, double hi) {
  const double v = value < lo ? lo : (value > hi ? hi : value);
  float f = static_cast<float>(v);
  if (static_cast<double>(f) < lo) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  if (static_cast<double>(f) > hi) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}

// The thetaddot row the Kalman filter predicts with (see FilterModel), read off the model itself.
estimation::ModelAccelRow<float> filter_accel_row(const ControllerConfig& c) {
  switch (c.filter_model) {
    case FilterModel::kPaperTorque:
      return estimation::accel_row_from_model<float>(model::continuous_model(c.joint, model::ModelStructure::kPaper));
    case FilterModel::kEquilibriumPlane:
      return estimation::accel_row_from_model<float>(
          model::continuous_model(c.joint, model::ModelStructure::kEquilibriumPlane));
    case FilterModel::kConstantVelocity:
      break;
  }
  return estimation::ModelAccelRow<float>{};
}

}  // namespace

// Each float bound is the nearest one that keeps the double compare's verdict: lo the smallest float f with
// double(f) >= lo, hi the largest with double(f) <= hi (-float_at_or_above(-hi)). Neither is ever the infinity
// on its own side (at most +-max), so an infinite x falls outside, as the double compare has it; a NaN limit gives an
// empty range.
JointController::FloatRange JointController::float_range(double lo, double hi) {
  FloatRange r;
  r.lo = float_at_or_above(lo);
  r.hi = -float_at_or_above(-hi);
  return r;
}

JointController::CommandRanges JointController::CommandRanges::from(const ControllerConfig& c) {
  CommandRanges r;
  r.theta_goal = float_range(c.mpc_limits.theta_min_rad, c.mpc_limits.theta_max_rad);
  r.stiffness_pressure =
      float_range(c.stiffness_limits.stiffness_pressure_min_kPa, c.stiffness_limits.stiffness_pressure_max_kPa);
  r.direct_pressure = float_range(c.mpc_limits.pressure_min_kPa, c.mpc_limits.pressure_max_kPa);
  return r;
}

const char* to_string(ConfigError error) {
  switch (error) {
    case ConfigError::kOk: return "ok";
    case ConfigError::kJointModel: return "joint model parameters invalid";
    case ConfigError::kTiming:
      return "inner period outside (0, 5 ms], MPC period outside 1..20 ticks or sensor latency outside 0..20 ticks";
    case ConfigError::kDiscretization: return "the model cannot be discretized at the MPC step";
    case ConfigError::kMpc: return "MPC weights, limits or settings invalid";
    case ConfigError::kBaselineMpc: return "2-state baseline weights, limits or settings invalid";
    case ConfigError::kPid: return "PID parameters invalid";
    case ConfigError::kFilter: return "Kalman filter parameters invalid";
    case ConfigError::kStiffness: return "stiffness target parameters invalid";
    case ConfigError::kSupervisor: return "supervisor parameters invalid";
    case ConfigError::kLimits: return "a limit exceeds the firmware's compiled limits";
    case ConfigError::kArmed: return "configuration changes only while disarmed";
  }
  return "unknown";
}

ConfigError JointController::configure(const ControllerConfig& c) {
  if (state_machine_.armed()) return ConfigError::kArmed;
  if (model::validate(c.joint) != model::ParamsStatus::kOk) return ConfigError::kJointModel;
  if (!(c.inner_period_s > 0.0f && c.inner_period_s <= 0.005f) || c.mpc_period_ticks < 1 ||
      c.mpc_period_ticks > 20 || c.sensor_latency_ticks < 0 || c.sensor_latency_ticks > kMaxLatencyTicks) {
    return ConfigError::kTiming;
  }
  if (!limits_within_firmware(c)) return ConfigError::kLimits;
  // The pressure loops integrate: whatever the plant, P settles on P_D. An identified b != a would have the
  // MPC predict P = (b/a) P_D at rest and leave an angle offset of (b/a - 1) of the plane angle.
  model::JointParams mpc_joint = c.joint;
  if (c.unity_pressure_gain) mpc_joint.pressure_gain_per_s = mpc_joint.pressure_pole_per_s;
  const model::ContinuousModel continuous = model::continuous_model(mpc_joint, c.mpc_model);
  model::DiscreteModel<double> discrete{};
  const double mpc_dt_s = static_cast<double>(c.inner_period_s) * c.mpc_period_ticks;
  if (model::discretize(continuous, mpc_dt_s, c.discretization, &discrete) != model::DiscretizeStatus::kOk) {
    return ConfigError::kDiscretization;
  }
  model::DiscreteModel<double> inner{};
  if (model::discretize(continuous, static_cast<double>(c.inner_period_s), c.discretization, &inner) !=
      model::DiscretizeStatus::kOk) {
    return ConfigError::kDiscretization;
  }
  if (control::validate(c.pid) != control::PidParamsStatus::kOk) return ConfigError::kPid;
  estimation::JointFilterParams<float> filter = c.filter;
  const estimation::ModelAccelRow<float> row = filter_accel_row(c);
  estimation::apply_accel_row(row, &filter);
  if (estimation::validate(filter) != estimation::FilterParamsStatus::kOk) return ConfigError::kFilter;
  control::StiffnessTargetParams<double> stiffness{};
  const control::StiffnessParamsStatus stiffness_status =
      c.explicit_stiffness_slope
          ? control::make_stiffness_target_params(c.stiffness_slope_kPa_per_rad, c.stiffness_limits, &stiffness)
          : control::make_stiffness_target_params(c.joint, c.stiffness_limits, &stiffness);
  if (stiffness_status != control::StiffnessParamsStatus::kOk) return ConfigError::kStiffness;
  if (validate(c.supervisor) != SupervisorParamsStatus::kOk) return ConfigError::kSupervisor;
  // The equilibrium-plane model's angle state is theta - alpha_1 (model::ModelStructure).
  const double theta_offset_rad = c.mpc_model == model::ModelStructure::kEquilibriumPlane ? c.joint.alpha1_rad : 0.0;
  control::mpc::MpcLimits mpc_limits = c.mpc_limits;
  mpc_limits.theta_min_rad -= theta_offset_rad;
  mpc_limits.theta_max_rad -= theta_offset_rad;
  if (control::mpc::validate(discrete, c.mpc_weights, mpc_limits, c.mpc_settings) !=
      control::mpc::ConfigStatus::kOk) {
    return ConfigError::kMpc;
  }
  if (control::baseline::TwoStateMpc<float, kMpcHorizon>::validate(c.joint, mpc_dt_s, c.baseline_weights,
                                                                   c.baseline_limits, c.baseline_settings) !=
      control::baseline::TwoStateConfigStatus::kOk) {
    return ConfigError::kBaselineMpc;
  }
  // Everything is valid: only now touch the running objects. Both solvers rebuild in place (no copy on the
  // stack: the firmware configures on 8 KiB); a numerical failure there leaves the controller unconfigured.
  if (baseline_.configure(c.joint, mpc_dt_s, c.baseline_weights, c.baseline_limits, c.baseline_settings) !=
      control::baseline::TwoStateConfigStatus::kOk) {
    configured_ = false;
    return ConfigError::kBaselineMpc;
  }
  if (mpc_.configure(discrete, c.mpc_weights, mpc_limits, c.mpc_settings) != control::mpc::ConfigStatus::kOk) {
    configured_ = false;
    return ConfigError::kMpc;
  }
  mpc_theta_offset_rad_ = static_cast<float>(theta_offset_rad);
  fill_below_kPa_ = float_at_or_above(c.mpc_limits.pressure_max_kPa);
  ranges_ = CommandRanges::from(c);
  const double vent_span_kPa = static_cast<double>(c.supervisor.over_pressure_kPa) - c.mpc_limits.pressure_max_kPa;
  vent_per_kPa_ = vent_span_kPa > 0.0 ? static_cast<float>(1.0 / vent_span_kPa) : 0.0f;
  inner_Ad_ = inner.Ad.cast<float>();
  inner_Bd_ = inner.Bd.cast<float>();
  for (auto& pid : pid_) pid.configure(c.pid);
  config_ = c;
  clock_.set_max_step(c.filter.gates.max_step_s);
  filter_params_ = filter;
  accel_row_ = row;
  // The plane's offset alpha_1 enters the filter's model like the disturbance does (theta_e = alpha_1 + ... + d).
  accel_offset_rad_per_s2_ = row.from_disturbance_per_s2 * static_cast<float>(c.joint.alpha1_rad);
  // Offset-free control needs the disturbance estimate and a prediction model with a restoring term.
  uses_disturbance_ = c.offset_free && row.from_disturbance_per_s2 != 0.0f &&
                      c.mpc_model == model::ModelStructure::kEquilibriumPlane;
  stiffness_ = stiffness.cast<float>();
  revalidate_setpoints(c);
  configured_ = true;
  state_machine_.finish_boot(true);
  return ConfigError::kOk;
}

void JointController::revalidate_setpoints(const ControllerConfig& c) {
  // ranges_ holds c's ranges already (configure() sets it first).
  const control::StiffnessLimits& s = c.stiffness_limits;
  if (!ranges_.stiffness_pressure.contains(refs_.stiffness_pressure_kPa)) {
    refs_.stiffness_pressure_kPa = float_within(s.stiffness_pressure_min_kPa, s.stiffness_pressure_min_kPa,
                                           s.stiffness_pressure_max_kPa);
  }
  const control::mpc::MpcLimits& l = c.mpc_limits;
  if (!ranges_.theta_goal.contains(refs_.theta_goal_rad)) {
    refs_.theta_goal_rad = float_within(0.0, l.theta_min_rad, l.theta_max_rad);
  }
  for (int i = 0; i < 2; ++i) {
    if (!ranges_.direct_pressure.contains(refs_.direct_pressure_kPa[i])) {
      refs_.direct_pressure_kPa[i] = float_within(l.pressure_min_kPa, l.pressure_min_kPa, l.pressure_max_kPa);
    }
    runner_.safe_desired_kPa[i] =
        float_within(static_cast<double>(runner_.safe_desired_kPa[i]), l.pressure_min_kPa, l.pressure_max_kPa);
  }
}

CommandStatus JointController::arm(uint64_t now_us) {
  if (state_machine_.state() == JointState::kIdle &&
      (state_machine_.latched_faults() != 0 || still_active_faults() != 0)) {
    return CommandStatus::kRefusedFaultStillActive;
  }
  const bool from_idle = state_machine_.state() == JointState::kIdle;
  const CommandStatus s = state_machine_.arm();
  if (s == CommandStatus::kAccepted) {
    last_command_us_ = now_us;
    if (from_idle) hold_where_it_is();
  }
  return s;
}

void JointController::hold_where_it_is() {
  const auto& l = config_.mpc_limits;
  const auto& st = config_.stiffness_limits;
  refs_.theta_goal_rad = clamped(estimate().theta_rad, l.theta_min_rad, l.theta_max_rad);
  const float mean_kPa = 0.5f * (sensors_.pressure_kPa[0] + sensors_.pressure_kPa[1]);
  refs_.stiffness_pressure_kPa = clamped(mean_kPa, st.stiffness_pressure_min_kPa, st.stiffness_pressure_max_kPa);
  for (int i = 0; i < 2; ++i) {
    refs_.direct_pressure_kPa[i] = clamped(sensors_.pressure_kPa[i], l.pressure_min_kPa, l.pressure_max_kPa);
  }
}

CommandStatus JointController::disarm(uint64_t now_us) {
  const CommandStatus s = state_machine_.disarm();
  if (s == CommandStatus::kAccepted) last_command_us_ = now_us;
  return s;
}

CommandStatus JointController::set_mode(uint8_t mode, uint64_t now_us) {
  const CommandStatus s = state_machine_.set_mode(mode);
  if (s == CommandStatus::kAccepted) last_command_us_ = now_us;
  return s;
}

CommandStatus JointController::set_setpoint(float theta_goal_rad, float stiffness_pressure_kPa, uint64_t now_us) {
  if (!ranges_.theta_goal.contains(theta_goal_rad) || !ranges_.stiffness_pressure.contains(stiffness_pressure_kPa)) {
    return CommandStatus::kRefusedOutOfRange;
  }
  refs_.theta_goal_rad = theta_goal_rad;
  refs_.stiffness_pressure_kPa = stiffness_pressure_kPa;
  last_command_us_ = now_us;
  return CommandStatus::kAccepted;
}

CommandStatus JointController::set_setpoint_stiffness(float theta_goal_rad, float stiffness_Nm_per_rad,
                                                     uint64_t now_us) {
  double ps_kPa = 0.0;
  if (control::stiffness_pressure_for(config_.stiffness_curve, config_.stiffness_limits,
                                      static_cast<double>(stiffness_Nm_per_rad),
                                      &ps_kPa) != control::StiffnessCommandStatus::kOk) {
    return CommandStatus::kRefusedOutOfRange;
  }
  return set_setpoint(theta_goal_rad, static_cast<float>(ps_kPa), now_us);
}

CommandStatus JointController::set_direct_pressures(float p_d0_kPa, float p_d1_kPa, uint64_t now_us) {
  if (!ranges_.direct_pressure.contains(p_d0_kPa) || !ranges_.direct_pressure.contains(p_d1_kPa)) {
    return CommandStatus::kRefusedOutOfRange;
  }
  refs_.direct_pressure_kPa[0] = p_d0_kPa;
  refs_.direct_pressure_kPa[1] = p_d1_kPa;
  last_command_us_ = now_us;
  return CommandStatus::kAccepted;
}

void JointController::emergency_stop() { state_machine_.emergency_stop(); }

CommandStatus JointController::reset_faults(uint64_t now_us) {
  last_command_us_ = now_us;
  runner_.solver_failed = false;
  const CommandStatus s = state_machine_.reset_faults(
      static_cast<uint16_t>(still_active_faults() & ~(kFaultCommandTimeout | kFaultMpcTrouble)));
  if (s == CommandStatus::kAccepted) runner_.reset_mpc_pending = true;
  return s;
}

}  // namespace softjoint::joint
