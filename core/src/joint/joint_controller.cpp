// JointController: the tick (the 1 kHz path; the firmware builds this file for speed) and the MPC step.
#include "softjoint/joint/joint_controller.hpp"

#include <cmath>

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

}  // namespace


// The pressure loop of bladder i towards its desired pressure. At or above the pressure limit in force the valve
// may not fill whatever the loop asks: the loop's own overshoot (a step of the desired pressure in baseline mode took a
// bladder from the 138 kPa limit to 146 kPa in the soak) must not reach the supervisor's over-pressure trip.
// Above the limit it also vents at least in proportion to the excess, fully at the trip: a fast move compresses
// the opposing bladder with its valve closed (the one-hour soak: 145.05 kPa in baseline mode), and the loop's
// own answer to a few kPa of error is too weak for that.
float JointController::pressure_loop(int i, float dt_s) {
  const float measured = sensors_.pressure_kPa[i];
  const float desired = runner_.desired_kPa[i];
  // measured < fill_below_kPa_ is exactly double(measured) < P_max (configure() says why). Everything here is
  // float: the Cortex-M4F emulates double, and the division below cost about 450 instructions a bladder at the
  // limit, which made a tick at the limit (a hold at +-60 deg) the inner loop's longest.
  if (measured < fill_below_kPa_) return pid_[i].step(desired, measured, dt_s);
  const float command = pid_[i].step_without_filling(desired, measured, dt_s);
  if (!(vent_per_kPa_ > 0.0f)) return -1.0f;  // no margin left: vent
  // Open to vent in proportion to the excess, fully at the over-pressure trip (a NaN reading: fully).
  const float share = (measured - fill_below_kPa_) * vent_per_kPa_;
  const float ceiling = -(share < 1.0f ? share : 1.0f);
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

// Fills every field but the applied pressures beyond latency_ticks (which no solve reads): *r may be a slot that
// holds the previous request (the firmware's mailbox, filled in place).
void JointController::make_mpc_request(MpcRequest* out) {
  const Estimate e = estimate();
  MpcRequest& r = *out;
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
  r.latency_ticks = config_.sensor_latency_ticks;  // 0..kMaxLatencyTicks (configure() checked it)
  int slot = applied_head_ - r.latency_ticks;
  if (slot < 0) slot += kMaxLatencyTicks;
  for (int k = 0; k < r.latency_ticks; ++k) {
    r.applied_kPa[k][0] = applied_kPa_[slot][0];
    r.applied_kPa[k][1] = applied_kPa_[slot][1];
    if (++slot == kMaxLatencyTicks) slot = 0;
  }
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
  // Plain loops: Eigen unrolls the product into about 700 bytes, and the firmware's flash is nearly full.
  for (int k = 0; k < q.latency_ticks; ++k) {
    float next[model::kStates];
    for (int i = 0; i < model::kStates; ++i) {
      float v = inner_Bd_(i, 0) * q.applied_kPa[k][0] + inner_Bd_(i, 1) * q.applied_kPa[k][1];
      for (int j = 0; j < model::kStates; ++j) v += inner_Ad_(i, j) * x0(j);
      next[i] = v;
    }
    for (int i = 0; i < model::kStates; ++i) x0(i) = next[i];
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
        if (!inline_solve && request != nullptr) {
          make_mpc_request(request);  // in place: no copy of its 220 bytes in the tick
          out->mpc_requested = true;
        } else {
          MpcRequest q;
          make_mpc_request(&q);
          if (inline_solve) {
            apply_mpc_result(solve_mpc_step(q));
            out->mpc_ran = true;
          }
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
  if (++applied_head_ == kMaxLatencyTicks) applied_head_ = 0;
  last_outputs_ = out;
  return out;
}

}  // namespace softjoint::joint
