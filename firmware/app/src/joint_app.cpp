#include "softjoint_fw/app/joint_app.hpp"

#include "softjoint/protocol/messages.hpp"
#include "softjoint/joint/parameter_table.hpp"

namespace softjoint::fw::app {
namespace {

constexpr uint32_t kCommandMask = (1u << protocol::kCommandBits) - 1u;

bool is_command(const protocol::CanFrame& f, uint8_t command) { return (f.id & kCommandMask) == command; }

uint8_t saturate8(uint32_t n) { return static_cast<uint8_t>(n > 255u ? 255u : n); }

}  // namespace

joint::ConfigError JointApp::boot(const joint::ControllerConfig& config, const joint::JointNodeSettings& settings) {
  const joint::ConfigError e = node_.boot(config, settings);
  const float period_s = node_.controller().config().inner_period_s;
  inner_period_us_ = static_cast<uint64_t>(period_s * 1e6f + 0.5f);
  mpc_period_work_ = static_cast<uint32_t>(static_cast<double>(period_s) *
                                           node_.controller().config().mpc_period_ticks * kTargetCoreHz);
  if (e != joint::ConfigError::kOk) return e;
  ParameterRecord& record = record_;
  record.count = 0;
  switch (port_->load_parameters(&record)) {
    case StoredRecord::kNone: stored_params_ = protocol::StoredParams::kNone; break;
    case StoredRecord::kRefused: stored_params_ = protocol::StoredParams::kRefused; break;
    case StoredRecord::kLoaded: {
      const int n = record.count < 0                            ? 0
                    : record.count < ParameterRecord::kCapacity ? record.count
                                                                : ParameterRecord::kCapacity;
      for (int i = 0; i < n; ++i) {
        if (node_.set_param(record.entries[i].id, record.entries[i].value) == protocol::ParamStatus::kOk) {
          ++stats_.params_restored;
        }
      }
      stored_params_ = static_cast<int>(stats_.params_restored) == n ? protocol::StoredParams::kApplied
                                                                    : protocol::StoredParams::kPartlyApplied;
      break;
    }
  }
  node_.report_stored_params(stored_params_);
  return e;
}

uint32_t JointApp::work_since(uint32_t counter0) { return (port_->work_counter() - counter0) * port_->work_per_count(); }

uint32_t JointApp::drain_plant_frames(bool* lockstep, uint32_t* lockstep_time_us) {
  protocol::CanFrame f;
  uint32_t n = 0;
  while (port_->receive_plant_frame(&f)) {
    ++n;
    node_.on_plant_frame(f);
    uint32_t sequence = 0;
    // Stop at a lockstep tick: frames behind it belong to the next tick.
    if (node_.take_lockstep_tick(&sequence, lockstep_time_us)) {
      *lockstep = true;
      break;
    }
  }
  return n;
}

uint32_t JointApp::drain_system_frames(uint64_t now_us, uint32_t* sent) {
  protocol::CanFrame f;
  uint32_t n = 0;
  const uint32_t most = port_->system_frames_per_tick();
  for (; n < most; ++n) {
    if (param_frame_held_) {
      if (mailbox_.busy()) return n;  // keep the order: nothing overtakes the held parameter frame
      f = held_param_frame_;
      param_frame_held_ = false;
    } else if (!port_->receive_system_frame(&f)) {
      return n;
    }
    if (is_command(f, protocol::ParamRequest::kCommand) && mailbox_.busy()) {
      held_param_frame_ = f;
      param_frame_held_ = true;
      ++stats_.param_frames_deferred;
      return n;
    }
    const uint32_t refused_before = node_.counters().param_refused;
    const joint::FrameOutcome outcome = node_.on_system_frame(f, now_us);
    note_param_set(f, refused_before);
    port_->system_frame_handled(f, outcome, now_us);
    *sent += send_system_frames();  // each command's answer at once: a burst would otherwise fill the node's ring
  }
  return n;  // the rest wait in the port's ring, in order, for the next ticks
}

void JointApp::note_param_set(const protocol::CanFrame& f, uint32_t refused_before) {
  if (!is_command(f, protocol::ParamRequest::kCommand)) return;
  protocol::ParamRequest request;
  if (protocol::decode(f, node_.settings().node_id, &request) != protocol::DecodeStatus::kOk) return;
  if (request.op == protocol::ParamOp::kSet && node_.counters().param_refused == refused_before) {
    store_pending_ = true;
  }
}

uint32_t JointApp::send_frames(const joint::TickOutputs& out) {
  port_->write_valves(out.valve_command);
  protocol::CanFrame f;
  uint32_t n = 0;
  if (node_.valve_command_frame(out, &f) && port_->send_plant_frame(f)) ++n;  // a real board has no plant bus
  return n + send_system_frames();
}

uint32_t JointApp::send_system_frames() {
  protocol::CanFrame f;
  uint32_t n = 0;
  while (node_.pop_tx(&f)) {
    if (port_->send_system_frame(f)) {
      ++n;
    } else {
      ++stats_.tx_dropped;
    }
  }
  return n;
}

void JointApp::keep_if_worst(const TickProfile& profile) {
  TickProfile* w = stats_.worst_ticks;
  if (profile.work <= w[kWorstTicks - 1].work) return;
  int i = kWorstTicks - 1;
  for (; i > 0 && w[i - 1].work < profile.work; --i) w[i] = w[i - 1];
  w[i] = profile;
}

void JointApp::inner_tick() {
  const uint32_t c0 = port_->work_counter();
  TickProfile profile;
  profile.tick = stats_.ticks;
  bool lockstep = false;
  uint32_t lockstep_time_us = 0;
  profile.plant_frames = saturate8(drain_plant_frames(&lockstep, &lockstep_time_us));
  const uint32_t c1 = port_->work_counter();
  const uint64_t now_us = lockstep ? lockstep_time_us : port_->now_us();
  if (lockstep) ++stats_.lockstep_ticks;
  bool overrun = has_ticked_ && now_us - last_tick_us_ > inner_period_us_ + inner_period_us_ / 2;
  if (overrun) ++stats_.tick_overruns;
  last_tick_us_ = now_us;
  has_ticked_ = true;

  // A finished solve is taken first: the mailbox is then idle, and parameter frames need not wait for it.
  joint::MpcResult result;
  uint32_t mpc_work_units = 0;
  const bool arrived = mailbox_.take(&result, &mpc_work_units);
  const joint::JointState state_before = node_.controller().state_machine().state();
  const joint::ControlMode mode_before = node_.controller().state_machine().mode();
  const uint32_t heartbeats_before = node_.counters().heartbeats_sent;
  const uint32_t telemetry_before = node_.counters().telemetry_sent;
  uint32_t sent = 0;
  profile.system_frames = saturate8(drain_system_frames(now_us, &sent));
  const uint32_t c2 = port_->work_counter();
  joint::TickInputs in = node_.take_tick_inputs(now_us);
  SensorReadings sensors;
  port_->read_sensors(&sensors);
  if (sensors.pressure_fresh) {
    in.pressure_fresh = true;
    in.pressure_kPa[0] = sensors.pressure_kPa[0];
    in.pressure_kPa[1] = sensors.pressure_kPa[1];
  }
  if (sensors.imu_fresh) {
    in.imu_fresh = true;
    in.imu = sensors.imu;
  }

  // A due request is written straight into the mailbox when it is idle (no 220-byte copies in the tick); when it
  // is not, into a scratch request that is dropped: an overrun.
  joint::MpcRequest* const slot = schedule_ == MpcSchedule::kSplit ? mailbox_.idle_slot() : nullptr;
  const joint::TickOutputs out =
      schedule_ == MpcSchedule::kInline
          ? node_.tick(in)
          : node_.tick_split(in, arrived ? &result : nullptr, slot != nullptr ? slot : &dropped_request_);
  const uint32_t c3 = port_->work_counter();
  last_outputs_ = out;
  if (out.mpc_ran) ++stats_.mpc_applied;
  if (out.mpc_requested && schedule_ == MpcSchedule::kSplit) {
    if (slot != nullptr) {
      mailbox_.publish();
      ++stats_.mpc_requests;
      port_->request_mpc();
    } else {
      ++stats_.mpc_overruns;
      overrun = true;
    }
  }
  sent += send_frames(out);
  port_->kick_watchdog();

  const uint32_t c4 = port_->work_counter();
  const uint32_t per_count = port_->work_per_count();
  const uint32_t work = (c4 - c0) * per_count;
  ++stats_.ticks;
  stats_.tick_work_total += work;
  if (work > stats_.tick_work_max) stats_.tick_work_max = work;
  if (work > stats_.worst_ticks[kWorstTicks - 1].work) {
    profile.work = work;
    profile.plant_rx_work = (c1 - c0) * per_count;
    profile.system_rx_work = (c2 - c1) * per_count;
    profile.control_work = (c3 - c2) * per_count;
    profile.tx_work = (c4 - c3) * per_count;
    profile.frames_sent = saturate8(sent);
    const joint::JointStateMachine& sm = node_.controller().state_machine();
    uint16_t events = 0;
    if (arrived) events |= kTickMpcArrived;
    if (out.mpc_ran) events |= kTickMpcApplied;
    if (out.mpc_requested) events |= kTickMpcRequested;
    if (node_.counters().heartbeats_sent != heartbeats_before) events |= kTickHeartbeat;
    if (node_.counters().telemetry_sent != telemetry_before) events |= kTickTelemetry;
    if (sm.state() != state_before || sm.mode() != mode_before) events |= kTickStateChange;
    if (lockstep) events |= kTickLockstep;
    profile.events = events;
    keep_if_worst(profile);
  }
  // Telemetry's solve time is that of the MPC step whose result this tick applied (inline: the whole tick's).
  const bool inline_mpc = schedule_ == MpcSchedule::kInline;
  if (inline_mpc && out.mpc_ran) stats_.mpc_work.add(work);
  const uint32_t solve_work = inline_mpc ? work : mpc_work_units;
  const uint32_t per_s = port_->work_per_second();
  const float compute_s = per_s == 0 ? 0.0f
                                     : static_cast<float>(out.mpc_ran ? solve_work : work) /
                                           static_cast<float>(per_s);
  node_.report_loop_timing(compute_s, overrun);
}

void JointApp::mpc_work() {
  joint::MpcRequest request;
  if (!mailbox_.begin(&request)) return;
  const uint32_t c0 = port_->work_counter();
  // solve_mpc_step touches only the solvers (joint_controller.hpp); the inner tick never does while it runs.
  const joint::MpcResult result = controller_->solve_mpc_step(request);
  const uint32_t work = work_since(c0);
  stats_.mpc_work.add(work);
  if (result.budget_exhausted) ++stats_.mpc_budget_exhausted;
  const int budget = controller_->config().mpc_settings.work_budget;
  if (budget > 0 && work > static_cast<uint32_t>(budget)) ++stats_.mpc_over_budget;
  if (work > mpc_period_work_) ++stats_.mpc_overruns_target;
  mailbox_.finish(result, work);
}

void JointApp::background() {
  if (!store_pending_) return;
  store_pending_ = false;
  // Only what differs from this image's defaults: an image with better defaults keeps the operator's choices
  // and takes its own for the rest. A configuration field is compared in its own type (a double default is not
  // a float32); a node parameter by the bus's value.
  ParameterRecord& record = record_;
  record.count = 0;
  const joint::ControllerConfig& config = node_.controller().config();
  for (std::size_t i = 0; i < joint::parameter_count(); ++i) {
    const joint::ParameterDef& info = joint::parameters()[i];
    if (!info.persisted || record.count >= ParameterRecord::kCapacity) continue;
    float value = 0.0f;
    if (!node_.get_param(info.bus_id, &value)) continue;
    const bool changed = info.fills_config() ? info.get(config) != info.default_value
                                             : static_cast<double>(value) != info.default_value;
    if (!changed) continue;
    record.entries[record.count].id = info.bus_id;
    record.entries[record.count].value = value;
    ++record.count;
  }
  if (port_->store_parameters(record)) {
    ++stats_.param_stores;
  } else {
    ++stats_.param_store_failures;
  }
}

}  // namespace softjoint::fw::app
