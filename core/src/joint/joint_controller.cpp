#include "softjoint/joint/joint_controller.hpp"

#include <cmath>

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

bool limits_within_firmware(const ControllerConfig& c) {
  const auto& l = c.mpc_limits;
  const double max_pressure_kPa = static_cast<double>(FirmwareLimits::kMaxPressure_kPa);
  const double max_angle_rad = static_cast<double>(FirmwareLimits::kMaxAbsAngle_rad);
  return l.pressure_min_kPa >= 0.0 && l.pressure_max_kPa <= max_pressure_kPa && l.theta_min_rad >= -max_angle_rad &&
         l.theta_max_rad <= max_angle_rad && c.stiffness_limits.pressure_max_kPa <= max_pressure_kPa &&
         c.stiffness_limits.pressure_min_kPa >= 0.0;
}

bool within(float value, double lo, double hi) {
  return std::isfinite(value) && static_cast<double>(value) >= lo && static_cast<double>(value) <= hi;
}

// The thetaddot row the Kalman filter predicts with (see FilterModel).
estimation::ModelAccelRow<float> filter_accel_row(const ControllerConfig& c) {
  const model::JointParams& j = c.joint;
  switch (c.filter_model) {
    case FilterModel::kPaperTorque:
      return estimation::accel_row_from_model<float>(model::continuous_model(j));
    case FilterModel::kEquilibriumPlane: {
      const double ks_over_i = j.stiffness_Nm_per_rad / j.inertia_kg_m2;
      estimation::ModelAccelRow<float> row;
      row.from_theta_per_s2 = static_cast<float>(-ks_over_i);
      row.from_thetadot_per_s = static_cast<float>(-j.damping_Nm_s_per_rad / j.inertia_kg_m2);
      row.from_p0_rad_per_s2_per_kPa = static_cast<float>(ks_over_i * j.alpha2_rad_per_kPa);
      row.from_p1_rad_per_s2_per_kPa = static_cast<float>(ks_over_i * j.alpha3_rad_per_kPa);
      return row;
    }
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
    case ConfigError::kTiming: return "inner period outside (0, 5 ms] or MPC period outside 1..20 ticks";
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
      c.mpc_period_ticks > 20) {
    return ConfigError::kTiming;
  }
  if (!limits_within_firmware(c)) return ConfigError::kLimits;
  const model::ContinuousModel continuous = model::continuous_model(c.joint, c.mpc_model);
  model::DiscreteModel<double> discrete{};
  const double mpc_dt_s = static_cast<double>(c.inner_period_s) * c.mpc_period_ticks;
  if (model::discretize(continuous, mpc_dt_s, c.discretization, &discrete) != model::DiscretizeStatus::kOk) {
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
  for (auto& pid : pid_) pid.configure(c.pid);
  config_ = c;
  filter_params_ = filter;
  accel_row_ = row;
  accel_offset_rad_per_s2_ = c.filter_model == FilterModel::kEquilibriumPlane
                                 ? static_cast<float>(c.joint.stiffness_Nm_per_rad * c.joint.alpha1_rad /
                                                      c.joint.inertia_kg_m2)
                                 : 0.0f;
  stiffness_ = stiffness.cast<float>();
  // Keep the operator's references valid under the new limits.
  if (!within(stiffness_pressure_kPa_, c.stiffness_limits.stiffness_pressure_min_kPa,
              c.stiffness_limits.stiffness_pressure_max_kPa)) {
    stiffness_pressure_kPa_ = static_cast<float>(c.stiffness_limits.stiffness_pressure_min_kPa);
  }
  configured_ = true;
  state_machine_.finish_boot(true);
  return ConfigError::kOk;
}

CommandStatus JointController::arm(uint64_t now_us) {
  if (state_machine_.state() == JointState::kIdle && (status_.latched_faults != 0 || still_active_faults() != 0)) {
    return CommandStatus::kRefusedFaultStillActive;
  }
  const CommandStatus s = state_machine_.arm();
  if (s == CommandStatus::kAccepted) last_command_us_ = now_us;
  return s;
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
  theta_goal_rad_ = theta_goal_rad;
  stiffness_pressure_kPa_ = stiffness_pressure_kPa;
  last_command_us_ = now_us;
  return CommandStatus::kAccepted;
}

CommandStatus JointController::set_direct_pressures(float p_d0_kPa, float p_d1_kPa, uint64_t now_us) {
  const double lo = config_.mpc_limits.pressure_min_kPa;
  const double hi = config_.mpc_limits.pressure_max_kPa;
  if (!within(p_d0_kPa, lo, hi) || !within(p_d1_kPa, lo, hi)) return CommandStatus::kRefusedOutOfRange;
  direct_pressure_kPa_[0] = p_d0_kPa;
  direct_pressure_kPa_[1] = p_d1_kPa;
  last_command_us_ = now_us;
  return CommandStatus::kAccepted;
}

void JointController::emergency_stop() { state_machine_.emergency_stop(); }

CommandStatus JointController::reset_faults(uint64_t now_us) {
  last_command_us_ = now_us;
  mpc_trouble_ = false;
  const CommandStatus s = state_machine_.reset_faults(
      static_cast<uint16_t>(still_active_faults() & ~(kFaultCommandTimeout | kFaultMpcTrouble)));
  if (s == CommandStatus::kAccepted) reset_mpc_pending_ = true;
  return s;
}

uint16_t JointController::still_active_faults() const {
  SupervisorInputs in;
  in.now_us = now_us_;
  in.last_command_us = last_command_us_;
  in.last_pressure_us = last_pressure_us_;
  in.last_imu_us = last_imu_us_;
  in.pressure_received = pressure_received_;
  in.imu_received = imu_received_;
  in.pressure_kPa[0] = status_.pressure_kPa[0];
  in.pressure_kPa[1] = status_.pressure_kPa[1];
  in.imu = last_imu_;
  in.theta_estimate_rad = status_.theta_rad;
  in.thetadot_estimate_rad_per_s = status_.thetadot_rad_per_s;
  in.armed = state_machine_.armed();
  in.mpc_running = state_machine_.state() == JointState::kClosedLoop &&
                   state_machine_.mode() == ControlMode::kPositionStiffnessMpc;
  in.mpc_trouble = mpc_trouble_;
  uint16_t faults = active_faults(config_.supervisor, in);
  if (!configured_) faults |= kFaultInvalidParameters;
  return faults;
}

void JointController::update_filter(const TickInputs& in) {
  const float dt_s = has_ticked_ ? static_cast<float>(in.now_us - last_tick_us_) * 1e-6f : config_.inner_period_s;
  // While the loops do not track P_D, the model's pressure torque is taken as zero (P_D = P).
  const bool tracking = state_machine_.safe_action() != SafeAction::kVent;
  const float pd0 = tracking ? desired_[0] : status_.pressure_kPa[0];
  const float pd1 = tracking ? desired_[1] : status_.pressure_kPa[1];
  const float drive = accel_row_.drive_rad_per_s2(status_.pressure_kPa[0], status_.pressure_kPa[1], pd0, pd1) +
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
  reset_mpc_pending_ = true;
  running_ = false;
}

void JointController::on_mode_entry() {
  running_mode_ = state_machine_.mode();
  running_ = true;
  for (int i = 0; i < 2; ++i) {
    const float p = status_.pressure_kPa[i];
    const float lo = static_cast<float>(config_.mpc_limits.pressure_min_kPa);
    const float hi = static_cast<float>(config_.mpc_limits.pressure_max_kPa);
    // Every mode starts from the pressures the bladders hold now, so nothing jumps.
    desired_[i] = p < lo ? lo : (p > hi ? hi : p);
    pid_[i].reset();
  }
  reset_mpc_pending_ = true;
  reset_baseline_pending_ = true;
  ++mpc_epoch_;  // a solve still running for the previous mode is dropped when it arrives
  baseline_input_rad_ = status_.theta_rad;  // the angle the joint holds now
  ticks_since_mpc_ = static_cast<uint32_t>(config_.mpc_period_ticks);  // solve in the first tick
}

MpcRequest JointController::make_mpc_request() {
  MpcRequest r;
  r.sequence = ++mpc_sequence_;
  r.epoch = mpc_epoch_;
  r.mode = running_mode_;
  r.reset_mpc_warm_start = reset_mpc_pending_;
  r.reset_baseline_warm_start = reset_baseline_pending_;
  reset_mpc_pending_ = reset_baseline_pending_ = false;
  r.theta_rad = status_.theta_rad;
  r.thetadot_rad_per_s = status_.thetadot_rad_per_s;
  r.pressure_kPa[0] = status_.pressure_kPa[0];
  r.pressure_kPa[1] = status_.pressure_kPa[1];
  r.previous_desired_kPa[0] = desired_[0];
  r.previous_desired_kPa[1] = desired_[1];
  r.theta_goal_rad = theta_goal_rad_;
  r.stiffness_pressure_kPa = stiffness_pressure_kPa_;
  r.baseline_input_rad = baseline_input_rad_;
  return r;
}

MpcResult JointController::solve_mpc_step(const MpcRequest& request) {
  if (request.reset_mpc_warm_start) mpc_.reset_warm_start();
  if (request.reset_baseline_warm_start) baseline_.reset_warm_start();
  return request.mode == ControlMode::kBaselineMpc ? solve_baseline(request) : solve_position_stiffness(request);
}

MpcResult JointController::solve_position_stiffness(const MpcRequest& q) {
  control::PressureTargets<float> targets;
  targets.p_t0_kPa = q.stiffness_pressure_kPa;
  targets.p_t1_kPa = q.stiffness_pressure_kPa;
  // The setpoint was checked when it was accepted, so this cannot refuse; the default keeps P_S if it did.
  control::compute_pressure_targets(stiffness_, q.theta_goal_rad, q.stiffness_pressure_kPa, &targets);
  model::StateVector<float> x0;
  x0(model::kThetaDot) = q.thetadot_rad_per_s;
  x0(model::kTheta) = q.theta_rad - mpc_theta_offset_rad_;
  x0(model::kP0) = q.pressure_kPa[0];
  x0(model::kP1) = q.pressure_kPa[1];
  const model::InputVector<float> previous(q.previous_desired_kPa[0], q.previous_desired_kPa[1]);
  const auto& solution = mpc_.solve(
      x0, previous,
      control::mpc::constant_reference<float, kMpcHorizon>(q.theta_goal_rad - mpc_theta_offset_rad_, targets.p_t0_kPa,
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
  status_.mpc_status = r.status;
  status_.mpc_iterations = r.iterations;
  ++status_.mpc_solves;
  if (r.budget_exhausted) ++status_.mpc_budget_exhausted;
  if (r.mode == ControlMode::kBaselineMpc) baseline_input_rad_ = r.baseline_input_rad;
  if (r.usable) {
    desired_[0] = r.desired_kPa[0];
    desired_[1] = r.desired_kPa[1];
  } else {
    mpc_trouble_ = true;
  }
}

void JointController::choose_desired_pressures(const MpcResult* arrived, MpcRequest* request, bool inline_solve,
                                               TickOutputs* out) {
  if (!running_ || running_mode_ != state_machine_.mode()) on_mode_entry();
  switch (running_mode_) {
    case ControlMode::kHoldPressures:
      break;  // desired_ keeps the pressures captured on entry
    case ControlMode::kDirectPressure:
      desired_[0] = direct_pressure_kPa_[0];
      desired_[1] = direct_pressure_kPa_[1];
      break;
    case ControlMode::kPositionStiffnessMpc:
    case ControlMode::kBaselineMpc:
      // A result solved for this mode run arrives first, so that a new request starts from the P_D it set.
      if (arrived != nullptr && arrived->epoch == mpc_epoch_ && arrived->mode == running_mode_) {
        apply_mpc_result(*arrived);
        out->mpc_ran = true;
      }
      if (++ticks_since_mpc_ >= static_cast<uint32_t>(config_.mpc_period_ticks)) {
        ticks_since_mpc_ = 0;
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

TickOutputs JointController::run_tick(const TickInputs& in, const MpcResult* arrived, MpcRequest* request,
                                      bool inline_solve) {
  TickOutputs out;
  now_us_ = in.now_us;
  if (in.pressure_fresh) {
    last_pressure_us_ = in.now_us;
    pressure_received_ = true;
    status_.pressure_kPa[0] = in.pressure_kPa[0];
    status_.pressure_kPa[1] = in.pressure_kPa[1];
  }
  if (in.imu_fresh) {
    last_imu_us_ = in.now_us;
    imu_received_ = true;
    last_imu_ = in.imu;
  }
  if (configured_) update_filter(in);
  if (filter_initialized_) {
    status_.theta_rad = filter_.x(estimation::kJointTheta);
    status_.thetadot_rad_per_s = filter_.x(estimation::kJointThetaDot);
    status_.gyro_bias_rad_per_s = filter_.x(estimation::kJointBias);
  }

  // Supervise. Missing inputs latch only once armed; disarmed, they keep arm() refused.
  const uint16_t active = still_active_faults();
  const uint16_t to_latch = state_machine_.armed() ? active : static_cast<uint16_t>(active & ~kStaleFaults);
  if (state_machine_.state() != JointState::kBoot) state_machine_.latch_faults(to_latch);

  const float dt_s = has_ticked_ ? static_cast<float>(in.now_us - last_tick_us_) * 1e-6f : config_.inner_period_s;
  const SafeAction action = state_machine_.safe_action();
  if (action == SafeAction::kNone) {
    choose_desired_pressures(arrived, request, inline_solve, &out);
    if (mpc_trouble_) {
      // The solver failed this tick: latch now and hold the last safe pressures in this very tick.
      state_machine_.latch_faults(kFaultMpcTrouble);
    } else {
      safe_desired_[0] = desired_[0];
      safe_desired_[1] = desired_[1];
    }
  }
  switch (state_machine_.safe_action()) {
    case SafeAction::kNone:
      for (int i = 0; i < 2; ++i) out.valve_command[i] = pid_[i].step(desired_[i], status_.pressure_kPa[i], dt_s);
      break;
    case SafeAction::kHoldPressures:
      running_ = false;
      for (int i = 0; i < 2; ++i) {
        desired_[i] = safe_desired_[i];
        out.valve_command[i] = pid_[i].step(desired_[i], status_.pressure_kPa[i], dt_s);
      }
      break;
    case SafeAction::kVent:
      enter_safe_state();
      desired_[0] = desired_[1] = 0.0f;
      out.valve_command[0] = out.valve_command[1] = -1.0f;
      break;
  }
  out.desired_pressure_kPa[0] = desired_[0];
  out.desired_pressure_kPa[1] = desired_[1];

  last_tick_us_ = in.now_us;
  has_ticked_ = true;
  status_.state = state_machine_.state();
  status_.mode = state_machine_.mode();
  status_.latched_faults = state_machine_.latched_faults();
  status_.desired_pressure_kPa[0] = desired_[0];
  status_.desired_pressure_kPa[1] = desired_[1];
  status_.theta_goal_rad = theta_goal_rad_;
  status_.stiffness_pressure_kPa = stiffness_pressure_kPa_;
  return out;
}

}  // namespace softjoint::joint
