#include "softjoint/joint/joint_controller.hpp"

#include <cmath>
#include <limits>

#include "softjoint/joint/firmware_limits.hpp"

namespace softjoint::joint {
namespace {

// A result that answers request q (the tick that applies it matches sequence, epoch and mode).
MpcResult result_for(const MpcRequest& q) {
  MpcResult r;
  r.sequence = q.sequence;
  r.epoch = q.epoch;
  r.mode = q.mode;
  return r;
}

using control::mpc::SolveStatus;

// Faults that describe missing inputs; while disarmed they only keep the joint from arming.
constexpr uint16_t kStaleFaults = kFaultCommandTimeout | kFaultPressureStale | kFaultImuStale;
// The plant monitor's bits latch like the stale ones: once armed; disarmed they keep arm() refused.
constexpr uint16_t kMonitorFaults = kFaultPressureResponse | kFaultLeak | kFaultSensorFrozen | kFaultGyroBias;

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

bool within(float value, double lo, double hi) {
  return std::isfinite(value) && static_cast<double>(value) >= lo && static_cast<double>(value) <= hi;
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
  const control::StiffnessLimits& s = c.stiffness_limits;
  if (!within(refs_.stiffness_pressure_kPa, s.stiffness_pressure_min_kPa, s.stiffness_pressure_max_kPa)) {
    refs_.stiffness_pressure_kPa = float_within(s.stiffness_pressure_min_kPa, s.stiffness_pressure_min_kPa,
                                           s.stiffness_pressure_max_kPa);
  }
  const control::mpc::MpcLimits& l = c.mpc_limits;
  if (!within(refs_.theta_goal_rad, l.theta_min_rad, l.theta_max_rad)) {
    refs_.theta_goal_rad = float_within(0.0, l.theta_min_rad, l.theta_max_rad);
  }
  for (int i = 0; i < 2; ++i) {
    if (!within(refs_.direct_pressure_kPa[i], l.pressure_min_kPa, l.pressure_max_kPa)) {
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
  if (!within(theta_goal_rad, config_.mpc_limits.theta_min_rad, config_.mpc_limits.theta_max_rad) ||
      !within(stiffness_pressure_kPa, config_.stiffness_limits.stiffness_pressure_min_kPa,
              config_.stiffness_limits.stiffness_pressure_max_kPa)) {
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
  const double lo = config_.mpc_limits.pressure_min_kPa;
  const double hi = config_.mpc_limits.pressure_max_kPa;
  if (!within(p_d0_kPa, lo, hi) || !within(p_d1_kPa, lo, hi)) return CommandStatus::kRefusedOutOfRange;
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

// The pressure loop of bladder i towards its desired pressure. At or above the pressure limit in force the valve
// may not fill whatever the loop asks: the loop's own overshoot (a step of the desired pressure in baseline mode took a
// bladder from the 138 kPa limit to 146 kPa in the soak) must not reach the supervisor's over-pressure trip.
// Above the limit it also vents at least in proportion to the excess, fully at the trip: a fast move compresses
// the opposing bladder with its valve closed (the one-hour soak: 145.05 kPa in baseline mode), and the loop's
// own answer to a few kPa of error is too weak for that.
float JointController::pressure_loop(int i, float dt_s) {
  const float measured = sensors_.pressure_kPa[i];
  const float desired = runner_.desired_kPa[i];
  const double limit = config_.mpc_limits.pressure_max_kPa;
  if (static_cast<double>(measured) < limit) return pid_[i].step(desired, measured, dt_s);
  const float command = pid_[i].step_without_filling(desired, measured, dt_s);
  const double span = static_cast<double>(config_.supervisor.over_pressure_kPa) - limit;
  if (!(span > 0.0)) return -1.0f;  // no margin left: vent
  const float ceiling = static_cast<float>(-std::fmin(1.0, (static_cast<double>(measured) - limit) / span));
  return std::fmin(command, ceiling);
}

uint16_t JointController::still_active_faults() const {
  const Estimate e = estimate();
  SupervisorInputs in;
  in.now_us = clock_.now_us();
  in.last_command_us = last_command_us_;
  in.last_pressure_us = sensors_.last_pressure_us;
  in.last_imu_us = sensors_.last_imu_us;
  in.pressure_received = sensors_.pressure_received;
  in.imu_received = sensors_.imu_received;
  in.pressure_kPa[0] = sensors_.pressure_kPa[0];
  in.pressure_kPa[1] = sensors_.pressure_kPa[1];
  in.imu = sensors_.imu;
  in.theta_estimate_rad = e.theta_rad;
  in.thetadot_estimate_rad_per_s = e.thetadot_rad_per_s;
  in.armed = state_machine_.armed();
  in.mpc_running = state_machine_.state() == JointState::kClosedLoop &&
                   state_machine_.mode() == ControlMode::kPositionStiffnessMpc;
  in.mpc_trouble = runner_.solver_failed;
  uint16_t faults = static_cast<uint16_t>(active_faults(config_.supervisor, in) | monitor_faults_);
  if (!configured_) faults |= kFaultInvalidParameters;
  if (clock_.recently_refused()) faults |= kFaultClock;
  return faults;
}

JointController::Estimate JointController::estimate() const {
  Estimate e;
  if (filter_initialized_) {
    e.theta_rad = filter_.x(estimation::kJointTheta);
    e.thetadot_rad_per_s = filter_.x(estimation::kJointThetaDot);
    e.gyro_bias_rad_per_s = filter_.x(estimation::kJointBias);
    e.disturbance_rad = filter_.x(estimation::kJointDisturbance);
  }
  return e;
}

ControllerStatus JointController::status() const {
  ControllerStatus s;
  s.state = state_machine_.state();
  s.mode = state_machine_.mode();
  s.latched_faults = state_machine_.latched_faults();
  const Estimate e = estimate();
  s.theta_rad = e.theta_rad;
  s.thetadot_rad_per_s = e.thetadot_rad_per_s;
  s.gyro_bias_rad_per_s = e.gyro_bias_rad_per_s;
  s.disturbance_rad = e.disturbance_rad;
  s.pressure_kPa[0] = sensors_.pressure_kPa[0];
  s.pressure_kPa[1] = sensors_.pressure_kPa[1];
  s.desired_pressure_kPa[0] = runner_.desired_kPa[0];
  s.desired_pressure_kPa[1] = runner_.desired_kPa[1];
  s.theta_goal_rad = refs_.theta_goal_rad;
  s.stiffness_pressure_kPa = refs_.stiffness_pressure_kPa;
  s.mpc_status = runner_.last_status;
  s.mpc_iterations = runner_.last_iterations;
  s.mpc_solves = runner_.solves;
  s.refused_ticks = clock_.refused_ticks();
  s.mpc_budget_exhausted = runner_.budget_exhausted;
  return s;
}

void JointController::update_filter(const TickInputs& in, float dt_s) {
  // While the loops do not track P_D, the model's pressure torque is taken as zero (P_D = P).
  const bool tracking = state_machine_.safe_action() != SafeAction::kVent;
  const float p0 = sensors_.pressure_kPa[0], p1 = sensors_.pressure_kPa[1];
  const float pd0 = tracking ? runner_.desired_kPa[0] : p0;
  const float pd1 = tracking ? runner_.desired_kPa[1] : p1;
  const float drive = accel_row_.drive_rad_per_s2(p0, p1, pd0, pd1) +
                      accel_offset_rad_per_s2_;
  if (in.imu_fresh) {
    if (!filter_initialized_) {
      const float theta0 = estimation::accel_angle_rad(in.imu.accel_x_m_per_s2, in.imu.accel_y_m_per_s2);
      if (std::isfinite(theta0)) {
        filter_ = estimation::joint_filter_reset(filter_params_, theta0);
        filter_initialized_ = true;
      }
      return;
    }
    estimation::JointFilterInput<float> input;
    input.imu = in.imu;
    input.drive_rad_per_s2 = drive;
    estimation::joint_filter_step(filter_, filter_params_, input, dt_s);
  } else if (filter_initialized_) {
    estimation::joint_filter_predict(filter_, filter_params_, drive, dt_s);
  }
}

void JointController::enter_safe_state() {
  for (auto& pid : pid_) pid.reset();
  runner_.reset_mpc_pending = true;
  runner_.running = false;
}

void JointController::on_mode_entry() {
  runner_.mode = state_machine_.mode();
  runner_.running = true;
  for (int i = 0; i < 2; ++i) {
    const float p = sensors_.pressure_kPa[i];
    const float lo = static_cast<float>(config_.mpc_limits.pressure_min_kPa);
    const float hi = static_cast<float>(config_.mpc_limits.pressure_max_kPa);
    // Every mode starts from the pressures the bladders hold now, so nothing jumps.
    runner_.desired_kPa[i] = p < lo ? lo : (p > hi ? hi : p);
    pid_[i].reset();
  }
  runner_.reset_mpc_pending = true;
  runner_.reset_baseline_pending = true;
  ++runner_.epoch;  // a solve still running for the previous mode is dropped when it arrives
  runner_.baseline_input_rad = estimate().theta_rad;  // the angle the joint holds now
  runner_.ticks_since_mpc = static_cast<uint32_t>(config_.mpc_period_ticks);  // solve in the first tick
}

MpcRequest JointController::make_mpc_request() {
  const Estimate e = estimate();
  MpcRequest r;
  r.sequence = ++runner_.sequence;
  r.epoch = runner_.epoch;
  r.mode = runner_.mode;
  r.reset_mpc_warm_start = runner_.reset_mpc_pending;
  r.reset_baseline_warm_start = runner_.reset_baseline_pending;
  runner_.reset_mpc_pending = runner_.reset_baseline_pending = false;
  r.theta_rad = e.theta_rad;
  r.thetadot_rad_per_s = e.thetadot_rad_per_s;
  r.pressure_kPa[0] = sensors_.pressure_kPa[0];
  r.pressure_kPa[1] = sensors_.pressure_kPa[1];
  r.previous_desired_kPa[0] = runner_.desired_kPa[0];
  r.previous_desired_kPa[1] = runner_.desired_kPa[1];
  r.theta_goal_rad = refs_.theta_goal_rad;
  r.stiffness_pressure_kPa = refs_.stiffness_pressure_kPa;
  r.disturbance_rad = uses_disturbance_ ? e.disturbance_rad : 0.0f;
  r.baseline_input_rad = runner_.baseline_input_rad;
  r.latency_ticks = config_.sensor_latency_ticks;
  for (int k = 0; k < r.latency_ticks; ++k) {
    const int slot = (applied_head_ - r.latency_ticks + k + 2 * kMaxLatencyTicks) % kMaxLatencyTicks;
    r.applied_kPa[k][0] = applied_kPa_[slot][0];
    r.applied_kPa[k][1] = applied_kPa_[slot][1];
  }
  return r;
}

MpcResult JointController::solve_mpc_step(const MpcRequest& request) {
  if (request.reset_mpc_warm_start) mpc_.reset_warm_start();
  if (request.reset_baseline_warm_start) baseline_.reset_warm_start();
  return request.mode == ControlMode::kBaselineMpc ? solve_baseline(request) : solve_position_stiffness(request);
}

MpcResult JointController::solve_position_stiffness(const MpcRequest& q) {
  // Offset-free (the disturbance model of joint_filter.hpp): the plane's offset is alpha_1 + d, so the MPC's
  // angle state theta - alpha_1 - d and its goal move together and a constant d leaves no steady angle error;
  // the pressure targets lie on the same plane, so P_S still sets the pressure level without pulling the angle.
  const float offset_rad = mpc_theta_offset_rad_ + q.disturbance_rad;
  control::PressureTargets<float> targets;
  targets.p_t0_kPa = q.stiffness_pressure_kPa;
  targets.p_t1_kPa = q.stiffness_pressure_kPa;
  // The setpoint was checked when it was accepted, so this cannot refuse; the default keeps P_S if it did.
  control::compute_pressure_targets(stiffness_, q.theta_goal_rad, q.stiffness_pressure_kPa, offset_rad, &targets);
  model::StateVector<float> x0;
  x0(model::kThetaDot) = q.thetadot_rad_per_s;
  x0(model::kTheta) = q.theta_rad - offset_rad;
  x0(model::kP0) = q.pressure_kPa[0];
  x0(model::kP1) = q.pressure_kPa[1];
  // The samples are latency_ticks old: predict the joint to now with what the pressure loops were given since.
  for (int k = 0; k < q.latency_ticks; ++k) {
    x0 = inner_Ad_ * x0 + inner_Bd_ * model::InputVector<float>(q.applied_kPa[k][0], q.applied_kPa[k][1]);
  }
  const model::InputVector<float> previous(q.previous_desired_kPa[0], q.previous_desired_kPa[1]);
  const auto& solution = mpc_.solve(
      x0, previous,
      control::mpc::constant_reference<float, kMpcHorizon>(q.theta_goal_rad - offset_rad, targets.p_t0_kPa,
                                                           targets.p_t1_kPa));
  MpcResult r = result_for(q);
  r.status = solution.status;
  r.iterations = solution.iterations;
  r.usable = solution.status == SolveStatus::kSolved || solution.status == SolveStatus::kIterationCap;
  r.budget_exhausted = solution.budget_exhausted;
  if (r.usable) {
    r.desired_kPa[0] = solution.first_input(0);
    r.desired_kPa[1] = solution.first_input(1);
  }
  r.baseline_input_rad = q.baseline_input_rad;
  return r;
}

MpcResult JointController::solve_baseline(const MpcRequest& q) {
  const auto& solution = baseline_.solve(q.theta_rad, q.thetadot_rad_per_s, q.baseline_input_rad, q.theta_goal_rad);
  MpcResult r = result_for(q);
  r.baseline_input_rad = solution.first_input_rad;
  r.iterations = solution.iterations;
  r.status = solution.iterations >= config_.baseline_settings.max_iterations ? SolveStatus::kIterationCap
                                                                             : SolveStatus::kSolved;
  r.usable = true;
  const control::baseline::PressurePair pd = control::baseline::pressures_for_equilibrium_angle(
      config_.joint, r.baseline_input_rad, q.stiffness_pressure_kPa,
      static_cast<float>(config_.mpc_limits.pressure_min_kPa), static_cast<float>(config_.mpc_limits.pressure_max_kPa));
  r.desired_kPa[0] = pd.p_d0_kPa;
  r.desired_kPa[1] = pd.p_d1_kPa;
  return r;
}

void JointController::apply_mpc_result(const MpcResult& r) {
  runner_.last_status = r.status;
  runner_.last_iterations = r.iterations;
  ++runner_.solves;
  if (r.budget_exhausted) ++runner_.budget_exhausted;
  if (r.mode == ControlMode::kBaselineMpc) runner_.baseline_input_rad = r.baseline_input_rad;
  if (r.usable) {
    runner_.desired_kPa[0] = r.desired_kPa[0];
    runner_.desired_kPa[1] = r.desired_kPa[1];
  } else {
    runner_.solver_failed = true;
  }
}

void JointController::choose_desired_pressures(const MpcResult* arrived, MpcRequest* request, bool inline_solve,
                                               TickOutputs* out) {
  if (!runner_.running || runner_.mode != state_machine_.mode()) on_mode_entry();
  switch (runner_.mode) {
    case ControlMode::kHoldPressures:
      break;  // the desired pressures stay those captured on entry
    case ControlMode::kDirectPressure:
      runner_.desired_kPa[0] = refs_.direct_pressure_kPa[0];
      runner_.desired_kPa[1] = refs_.direct_pressure_kPa[1];
      break;
    case ControlMode::kPositionStiffnessMpc:
    case ControlMode::kBaselineMpc:
      // A result solved for this mode run arrives first, so that a new request starts from the P_D it set.
      if (arrived != nullptr && arrived->epoch == runner_.epoch && arrived->mode == runner_.mode) {
        apply_mpc_result(*arrived);
        out->mpc_ran = true;
      }
      if (++runner_.ticks_since_mpc >= static_cast<uint32_t>(config_.mpc_period_ticks)) {
        runner_.ticks_since_mpc = 0;
        const MpcRequest q = make_mpc_request();
        if (inline_solve) {
          apply_mpc_result(solve_mpc_step(q));
          out->mpc_ran = true;
        } else if (request != nullptr) {
          *request = q;
          out->mpc_requested = true;
        }
      }
      break;
    case ControlMode::kVent:
      break;  // not reachable: the state machine keeps kVent out of kClosedLoop
  }
}

TickOutputs JointController::tick(const TickInputs& in) { return run_tick(in, nullptr, nullptr, true); }

TickOutputs JointController::tick_inner(const TickInputs& in, const MpcResult* arrived, MpcRequest* request) {
  return run_tick(in, arrived, request, false);
}

TickOutputs JointController::refuse_tick(const TickTime& time) {
  if (time.fault_persists && state_machine_.state() != JointState::kBoot) state_machine_.latch_faults(kFaultClock);
  TickOutputs out = last_outputs_;  // nothing new is computed from a time that makes no sense
  out.mpc_ran = out.mpc_requested = false;
  if (state_machine_.safe_action() == SafeAction::kVent) {
    enter_safe_state();
    runner_.desired_kPa[0] = runner_.desired_kPa[1] = 0.0f;
    out.valve_command[0] = out.valve_command[1] = -1.0f;
    out.desired_pressure_kPa[0] = out.desired_pressure_kPa[1] = 0.0f;
  }
  last_outputs_ = out;
  return out;
}

void JointController::update_monitor(const TickInputs& in, float dt_s) {
  PlantMonitorInputs m;
  m.dt_s = dt_s;
  m.pressure_fresh = in.pressure_fresh;
  m.pressure_kPa[0] = in.pressure_kPa[0];
  m.pressure_kPa[1] = in.pressure_kPa[1];
  m.imu_fresh = in.imu_fresh;
  m.imu = in.imu;
  m.lever_arm_m = config_.filter.lever_arm_m;
  // The commands in force while these samples were taken: the previous tick's.
  m.valve_command[0] = last_outputs_.valve_command[0];
  m.valve_command[1] = last_outputs_.valve_command[1];
  monitor_faults_ = plant_monitor_update(config_.supervisor.monitor, m, &monitor_);
}

TickOutputs JointController::run_tick(const TickInputs& in, const MpcResult* arrived, MpcRequest* request,
                                      bool inline_solve) {
  const TickTime time = clock_.judge(in.now_us, config_.inner_period_s);
  if (!time.accepted) return refuse_tick(time);
  if (in.pressure_fresh) {
    sensors_.last_pressure_us = in.now_us;
    sensors_.pressure_received = true;
    sensors_.pressure_kPa[0] = in.pressure_kPa[0];
    sensors_.pressure_kPa[1] = in.pressure_kPa[1];
  }
  if (in.imu_fresh) {
    sensors_.last_imu_us = in.now_us;
    sensors_.imu_received = true;
    sensors_.imu = in.imu;
  }
  if (configured_) {
    update_filter(in, time.dt_s);
    update_monitor(in, time.dt_s);
  }

  // Supervise. Missing inputs latch only once armed (disarmed, they keep arm() refused) and go on latching in the
  // fault state: when a node dies its streams go stale a tick or two apart, and the first one's fault must not
  // hide the others from the operator.
  const uint16_t active = still_active_faults();
  // kFaultClock is latched by refuse_tick() alone; here it only reports a recent refusal (arm and reset wait).
  const uint16_t supervised = static_cast<uint16_t>(active & ~kFaultClock);
  const bool latch_stale = state_machine_.armed() || state_machine_.state() == JointState::kFault;
  const uint16_t to_latch =
      latch_stale ? supervised : static_cast<uint16_t>(supervised & ~(kStaleFaults | kMonitorFaults));
  if (state_machine_.state() != JointState::kBoot) state_machine_.latch_faults(to_latch);

  TickOutputs out;
  if (state_machine_.safe_action() == SafeAction::kNone) {
    choose_desired_pressures(arrived, request, inline_solve, &out);
    if (runner_.solver_failed) {
      // The solver failed this tick: latch now and hold the last safe pressures in this very tick.
      state_machine_.latch_faults(kFaultMpcTrouble);
    } else {
      runner_.safe_desired_kPa[0] = runner_.desired_kPa[0];
      runner_.safe_desired_kPa[1] = runner_.desired_kPa[1];
    }
  }
  switch (state_machine_.safe_action()) {
    case SafeAction::kNone:
      for (int i = 0; i < 2; ++i) out.valve_command[i] = pressure_loop(i, time.dt_s);
      break;
    case SafeAction::kHoldPressures:
      runner_.running = false;
      for (int i = 0; i < 2; ++i) {
        runner_.desired_kPa[i] = runner_.safe_desired_kPa[i];
        out.valve_command[i] = pressure_loop(i, time.dt_s);
      }
      break;
    case SafeAction::kVent:
      enter_safe_state();
      runner_.desired_kPa[0] = runner_.desired_kPa[1] = 0.0f;
      out.valve_command[0] = out.valve_command[1] = -1.0f;
      break;
  }
  out.desired_pressure_kPa[0] = runner_.desired_kPa[0];
  out.desired_pressure_kPa[1] = runner_.desired_kPa[1];
  applied_kPa_[applied_head_][0] = runner_.desired_kPa[0];
  applied_kPa_[applied_head_][1] = runner_.desired_kPa[1];
  applied_head_ = (applied_head_ + 1) % kMaxLatencyTicks;
  last_outputs_ = out;
  return out;
}

}  // namespace softjoint::joint
