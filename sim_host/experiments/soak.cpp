// The soak (issue 13): hours of simulated time through the JointNode the boards run (frames through the codec to
// on_system_frame, the sensors handed over as the board's drivers do, the board's tick time), the tuned
// controller in closed loop most of the time, and a seeded random operator and plant:
//   - an operator heartbeat every 100 ms, and at random (about 7 a second) one of: a setpoint or direct pressure
//     within the limits in force, a mode, arm / disarm, a garbage frame (random id of another node, or this node's
//     command ids with a wrong length; never this node's emergency stop id, which acts on its id alone), a flood
//     (8 junk frames a tick for 20..300 ms while the operator's frames still get through), a parameter set (while
//     armed it must be refused; while disarmed within the table, or deliberately outside it), a parameter get, a
//     version request;
//   - rarer episodes: an emergency stop (every ~2 min), an operator silence longer than the command timeout
//     (every ~5 min), a plant fault of design/PLANT.md with random channel, size and duration 0.1..2 s (every
//     ~30 s); after a latch the operator waits for its cause to end, clears the faults, re-arms and goes on.
// Checked every tick and counted in the summary: a fault latch must have a cause the soak made (a stop, a silence,
// a plant fault active or ended within kGrace_s); no NaN in the valve commands or the controller's status (its
// measured pressures aside while a sensor fault makes them NaN: those ticks' telemetry cannot be encoded and is
// counted as dropped, the only encode errors allowed); valve
// commands in [-1, 1] and vented while latched (the hold of MPC trouble aside); the plant's pressure below the
// supervisor's over-pressure limit (plus the pressure sensor's error) while no plant fault is on; desired pressures within the MPC limits while the
// loops drive; no parameter set accepted while armed; every frame accounted for, the node's counters and the
// controller's equal to the soak's own tally of what it gave and what came back (acks, parameter responses,
// heartbeats).
#include "soak.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <utility>

#include "experiments.hpp"
#include "lockstep.hpp"
#include "plant.hpp"
#include "rng.hpp"
#include "sensor_inputs.hpp"
#include "softjoint/joint/joint_node.hpp"
#include "softjoint/protocol/message_fields.hpp"
#include "softjoint/joint/parameter_table.hpp"

namespace softjoint::experiments {

bool SoakResult::pass() const {
  return unexpected_faults == 0 && nan_ticks == 0 && valve_out_of_range == 0 && unsafe_after_latch == 0 &&
         pressure_over_limit == 0 && desired_out_of_limits == 0 && armed_param_set_accepted == 0 &&
         counter_mismatches == 0 && refused_ticks == 0 && undecodable_tx == 0 && acks == acks_expected &&
         param_responses == param_responses_expected && heartbeats == heartbeats_expected;
}

namespace {

namespace proto = protocol;
using joint::JointState;

constexpr uint8_t kNode = 1;
constexpr uint8_t kOtherNode = 2;
constexpr double kGrace_s = 1.0;            // a latch this long after its cause ended is still explained by it
constexpr double kActionsPerSecond = 7.0;
constexpr double kPlantFaultEvery_s = 30.0;
constexpr double kStopEvery_s = 120.0;
constexpr double kSilenceEvery_s = 300.0;
constexpr std::size_t kMaxReported = 20;

uint64_t us(double s) { return static_cast<uint64_t>(s * 1e6 + 0.5); }

bool acknowledged(uint8_t command) {
  return command == proto::EmergencyStop::kCommand || command == proto::ArmRequest::kCommand ||
         command == proto::SetMode::kCommand || command == proto::Setpoint::kCommand ||
         command == proto::SetpointStiffness::kCommand || command == proto::DirectPressure::kCommand ||
         command == proto::ParamRequest::kCommand;
}

bool counted_as_command(proto::MessageKind kind) {
  using K = proto::MessageKind;
  return kind == K::kArmRequest || kind == K::kSetMode || kind == K::kSetpoint || kind == K::kSetpointStiffness ||
         kind == K::kDirectPressure || kind == K::kOperatorHeartbeat || kind == K::kEmergencyStop;
}

class Soak {
 public:
  Soak(const RunContext& ctx, SoakResult* r) : ctx_(ctx), r_(r), rng_(ctx.seed * 0x9E3779B97F4A7C15ull + 13) {}

  bool setup(std::string* error) {
    closed_loop::Scenario scenario;
    scenario.plant_overrides = ctx_.plant_overrides;
    if (!closed_loop::make_plant_params(scenario, ctx_.plant_file, &plant_params_, error)) return false;
    plant_ = std::make_unique<sim::Plant>(plant_params_, ctx_.seed);
    controller_ = std::make_unique<joint::JointController>();
    node_ = std::make_unique<joint::JointNode>(controller_.get());
    joint::JointNodeSettings settings;
    settings.node_id = kNode;
    if (node_->boot(ctx_.controller, settings) != joint::ConfigError::kOk) {
      *error = "the controller refused the configuration";
      return false;
    }
    boot_config_ = controller_->config();
    // The supervisor trips on the measured pressure: the true one may pass its limit by the sensor's error
    // (a fixed offset drawn per sensor plus noise), allowed here up to 4 standard deviations of each.
    r_->over_pressure_limit_kPa = static_cast<double>(boot_config_.supervisor.over_pressure_kPa) +
                                  4e-3 * (plant_params_.pressure_offset_sd_Pa + plant_params_.pressure_noise_sd_Pa);
    for (std::size_t i = 0; i < joint::parameter_count() && i < kMaxParams; ++i) {
      node_->get_param(joint::parameters()[i].bus_id, &boot_params_[i]);
    }
    next_fault_us_ = us(exp_interval(kPlantFaultEvery_s));
    next_stop_us_ = us(exp_interval(kStopEvery_s));
    next_silence_us_ = us(exp_interval(kSilenceEvery_s));
    return true;
  }

  bool run(uint64_t ticks, std::string* error) {
    for (uint64_t k = 0; k < ticks; ++k) {
      now_us_ = (k + 1) * 1000u;
      if (!operator_step(error)) return false;
      tick();
    }
    finish();
    return true;
  }

 private:
  double exp_interval(double mean_s) { return -mean_s * std::log(rng_.uniform()); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * rng_.uniform(); }
  uint32_t below(uint32_t n) { return static_cast<uint32_t>(rng_.next_u64() % n); }
  bool silent() const { return now_us_ < silence_until_us_; }
  bool armed() const { return controller_->state_machine().armed(); }
  void explain_until(uint64_t t_us) {
    if (t_us > cause_until_us_) cause_until_us_ = t_us;
  }

  struct FrameOutcomeTally {
    joint::FrameOutcome outcome;
    proto::ParamStatus param_status;  // of the last param_response the node sent
  };

  // Hands one system-bus frame to the node and books what it did and what it sent back.
  FrameOutcomeTally give(const proto::CanFrame& f, proto::MessageKind kind) {
    ++r_->frames_given;
    const bool ours = !proto::is_reserved_id(f.id) && proto::node_of(f.id) == kNode;
    if (ours && acknowledged(proto::command_of(f.id))) ++r_->acks_expected;
    if (ours && proto::command_of(f.id) == proto::ParamRequest::kCommand) ++r_->param_responses_expected;
    const joint::FrameOutcome outcome = node_->on_system_frame(f, now_us_);
    switch (outcome) {
      case joint::FrameOutcome::kAccepted:
        ++r_->outcome_accepted;
        if (counted_as_command(kind)) ++r_->accepted_operator_commands;
        break;
      case joint::FrameOutcome::kRefused: ++r_->outcome_refused; break;
      case joint::FrameOutcome::kMalformed: ++r_->outcome_malformed; break;
      case joint::FrameOutcome::kUnknown: ++r_->outcome_unknown; break;
      case joint::FrameOutcome::kIgnored: ++r_->outcome_ignored; break;
      case joint::FrameOutcome::kWrongBus: ++r_->outcome_wrong_bus; break;
    }
    drain();
    return {outcome, last_param_status_};
  }
  template <typename M>
  FrameOutcomeTally send(const M& message, proto::MessageKind kind) {
    proto::CanFrame f;
    if (proto::encode(kNode, message, &f) != proto::EncodeStatus::kOk) return {joint::FrameOutcome::kMalformed, {}};
    ++r_->valid_commands;
    if (kind != proto::MessageKind::kOperatorHeartbeat) {
      std::string text = proto::message_info(kind) != nullptr ? proto::message_info(kind)->name : "?";
      proto::Message full;
      double v = 0.0;
      for (uint8_t i = 0; proto::decode(f, kNode, &full) == proto::DecodeStatus::kOk && proto::get_field(full, i, &v);
           ++i) {
        text += " " + std::to_string(v);
      }
      trace(text);
    }
    return give(f, kind);
  }

  // The last few things the soak did, attached to an unexpected event's report.
  void trace(const std::string& what) {
    trace_[trace_next_ % kTrace] = std::to_string(static_cast<double>(now_us_) * 1e-6) + " s " + what;
    ++trace_next_;
  }
  std::string recent() const {
    std::string out;
    for (std::size_t i = trace_next_ > kTrace ? trace_next_ - kTrace : 0; i < trace_next_; ++i) {
      out += "; " + trace_[i % kTrace];
    }
    return out;
  }

  void drain() {
    proto::CanFrame f;
    while (node_->pop_tx(&f)) {
      proto::Message m;
      if (proto::decode(f, proto::kAnyNode, &m) != proto::DecodeStatus::kOk) {
        ++r_->undecodable_tx;
        continue;
      }
      switch (m.kind) {
        case proto::MessageKind::kCommandAck: ++r_->acks; break;
        case proto::MessageKind::kParamResponse:
          ++r_->param_responses;
          last_param_status_ = m.param_response.status;
          break;
        case proto::MessageKind::kHeartbeat: ++r_->heartbeats; break;
        case proto::MessageKind::kTelemetryState:
        case proto::MessageKind::kTelemetryControl: ++r_->telemetry_frames; break;
        case proto::MessageKind::kVersionReply: ++r_->version_replies; break;
        default: break;
      }
    }
  }

  void arm_and_run() {
    proto::ArmRequest a;
    a.action = proto::ArmAction::kArm;
    send(a, proto::MessageKind::kArmRequest);
    proto::SetMode m;
    m.mode = proto::ControlMode::kMpc;
    send(m, proto::MessageKind::kSetMode);
  }

  proto::CanFrame garbage() {
    proto::CanFrame f;
    if (below(2) == 0) {
      // Another node's id (or a reserved one), any length, any bytes.
      const uint32_t node = below(2) == 0 ? kOtherNode : 56u + below(8);
      f.id = ((node << proto::kCommandBits) | below(32)) & 0x7FFu;
      f.dlc = static_cast<uint8_t>(below(16));
    } else {
      // One of this node's command ids with a wrong length: malformed, answered with a refusal.
      uint32_t command = below(32);
      if (command == proto::EmergencyStop::kCommand) command = proto::SetMode::kCommand;
      f.id = (static_cast<uint32_t>(kNode) << proto::kCommandBits) | command;
      f.dlc = static_cast<uint8_t>(below(8));
    }
    for (uint8_t& b : f.data) b = static_cast<uint8_t>(below(256));
    return f;
  }

  proto::CanFrame flood_frame() {
    proto::CanFrame f;
    f.id = below(2) == 0 ? 0x000u : ((static_cast<uint32_t>(kOtherNode) << proto::kCommandBits) | below(32));
    f.dlc = 8;
    for (uint8_t& b : f.data) b = static_cast<uint8_t>(below(256));
    return f;
  }

  void param_set() {
    proto::ParamRequest p;
    p.op = proto::ParamOp::kSet;
    // Parameters whose values near the boot ones keep the joint working; sometimes a value outside the table.
    static constexpr uint16_t kIds[] = {2, 13, 20, 21, 22, 23, 30, 31};
    const uint16_t id = kIds[below(sizeof kIds / sizeof kIds[0])];
    const joint::ParameterDef* info = joint::find_parameter(id);
    std::size_t index = 0;
    while (joint::parameters()[index].bus_id != id) ++index;
    const float boot = boot_params_[index];
    if (below(5) == 0) {
      p.param_id = id;
      p.value = static_cast<float>(info->max + 1.0 + std::fabs(info->max));  // outside the table: refused
    } else if (id == 2) {
      static constexpr float kRates[] = {0.0f, 50.0f, 100.0f, 200.0f, 500.0f};
      p.param_id = id;
      p.value = kRates[below(5)];
    } else {
      p.param_id = id;
      p.value = static_cast<float>(std::fmin(info->max, std::fmax(info->min, static_cast<double>(boot) * uniform(0.9, 1.1))));
    }
    const bool was_armed = armed();
    (was_armed ? r_->param_sets_armed : r_->param_sets_disarmed) += 1;
    const FrameOutcomeTally t = send(p, proto::MessageKind::kParamRequest);
    if (was_armed && t.param_status == proto::ParamStatus::kOk) ++r_->armed_param_set_accepted;
    if (!was_armed && t.param_status == proto::ParamStatus::kOk) ++r_->param_sets_disarmed_accepted;
  }

  void random_action() {
    const joint::ControllerConfig& c = controller_->config();
    const uint32_t pick = below(100);
    if (pick < 18) {
      proto::Setpoint s;
      s.theta_goal_rad = static_cast<float>(uniform(0.9 * c.mpc_limits.theta_min_rad, 0.9 * c.mpc_limits.theta_max_rad));
      s.stiffness_pressure_kPa = static_cast<float>(
          uniform(c.stiffness_limits.stiffness_pressure_min_kPa, c.stiffness_limits.stiffness_pressure_max_kPa));
      send(s, proto::MessageKind::kSetpoint);
    } else if (pick < 24) {
      static constexpr proto::ControlMode kModes[] = {proto::ControlMode::kMpc, proto::ControlMode::kMpc,
                                                      proto::ControlMode::kBaseline, proto::ControlMode::kHoldPressures,
                                                      proto::ControlMode::kDirectPressure, proto::ControlMode::kVent};
      proto::SetMode m;
      m.mode = kModes[below(6)];
      send(m, proto::MessageKind::kSetMode);
    } else if (pick < 30) {
      proto::DirectPressure d;
      d.pressure_d0_kPa = static_cast<float>(uniform(c.mpc_limits.pressure_min_kPa, c.mpc_limits.pressure_max_kPa));
      d.pressure_d1_kPa = static_cast<float>(uniform(c.mpc_limits.pressure_min_kPa, c.mpc_limits.pressure_max_kPa));
      send(d, proto::MessageKind::kDirectPressure);
    } else if (pick < 36) {
      arm_and_run();
    } else if (pick < 38) {
      proto::ArmRequest a;
      a.action = proto::ArmAction::kDisarm;
      send(a, proto::MessageKind::kArmRequest);
    } else if (pick < 52) {
      ++r_->garbage_frames;
      give(garbage(), proto::MessageKind::kNone);
    } else if (pick < 54) {
      ++r_->floods;
      flood_until_us_ = now_us_ + us(uniform(0.02, 0.3));
    } else if (pick < 66) {
      param_set();
    } else if (pick < 70) {
      proto::ParamRequest p;
      p.op = proto::ParamOp::kGet;
      p.param_id = joint::parameters()[below(static_cast<uint32_t>(joint::parameter_count()))].bus_id;
      ++r_->param_gets;
      send(p, proto::MessageKind::kParamRequest);
    } else if (pick < 72) {
      send(proto::VersionRequest{}, proto::MessageKind::kVersionRequest);
    }
  }

  sim::FaultEvent random_plant_fault() {
    using T = sim::FaultType;
    sim::FaultEvent f;
    f.start_s = static_cast<double>(now_us_) * 1e-6 + 0.001;
    f.duration_s = uniform(0.1, 2.0);
    const int channel01 = static_cast<int>(below(2));
    const double sign = below(2) == 0 ? -1.0 : 1.0;
    switch (below(10)) {
      case 0: f.type = T::kValveStuck; f.channel = channel01; f.magnitude = uniform(-1.0, 1.0); break;
      case 1: f.type = T::kValveLeak; f.channel = channel01; f.magnitude = uniform(0.0, 0.5); break;
      case 2: f.type = T::kBurstBladder; f.channel = channel01; f.magnitude = 3.0; break;
      case 3: f.type = T::kSensorDropout; f.channel = static_cast<int>(below(4)); break;
      case 4: f.type = T::kSensorFreeze; f.channel = static_cast<int>(below(4)); break;
      case 5:
        f.type = T::kSensorDrift;
        f.channel = static_cast<int>(below(4));
        f.magnitude = sign * (f.channel < 2 ? uniform(0.0, 50000.0) : f.channel == 2 ? uniform(0.0, 1.0) : uniform(0.0, 5.0));
        break;
      case 6: f.type = T::kSensorNaN; f.channel = static_cast<int>(below(4)); break;
      case 7: f.type = T::kGyroBiasStep; f.magnitude = sign * uniform(0.0, 0.5); break;
      case 8: f.type = T::kSupplyDrop; f.magnitude = uniform(0.0, 100000.0); break;
      default: f.type = T::kExternalTorquePulse; f.magnitude = sign * uniform(0.0, 3.0); break;
    }
    return f;
  }

  bool operator_step(std::string* error) {
    // Rare episodes.
    if (now_us_ >= next_fault_us_) {
      const sim::FaultEvent f = random_plant_fault();
      if (!plant_->add_fault(f, error)) return false;
      trace(std::string("plant fault ") + sim::to_string(f.type) + " ch " + std::to_string(f.channel) + " for " +
            std::to_string(f.duration_s) + " s, " + std::to_string(f.magnitude));
      ++r_->plant_faults;
      fault_until_us_ = std::max(fault_until_us_, us(f.start_s + f.duration_s));
      explain_until(us(f.start_s + f.duration_s + kGrace_s));
      next_fault_us_ = now_us_ + us(exp_interval(kPlantFaultEvery_s));
    }
    if (now_us_ >= next_silence_us_) {
      ++r_->operator_silences;
      const double timeout_s = static_cast<double>(controller_->config().supervisor.command_timeout_s);
      silence_until_us_ = now_us_ + us(timeout_s + uniform(0.1, 0.5));
      explain_until(silence_until_us_ + us(kGrace_s));
      next_silence_us_ = now_us_ + us(exp_interval(kSilenceEvery_s));
    }
    if (silent()) return true;
    if ((now_us_ / 1000u) % 100u == 0u) send(proto::OperatorHeartbeat{}, proto::MessageKind::kOperatorHeartbeat);
    if (now_us_ < flood_until_us_) {
      for (int i = 0; i < 8; ++i) {
        ++r_->flood_frames;
        give(flood_frame(), proto::MessageKind::kNone);
      }
    }
    if (now_us_ >= next_stop_us_) {
      ++r_->emergency_stops;
      explain_until(now_us_ + us(kGrace_s));
      send(proto::EmergencyStop{}, proto::MessageKind::kEmergencyStop);
      next_stop_us_ = now_us_ + us(exp_interval(kStopEvery_s));
    }
    // A latched fault: wait for the cause to end, clear, re-arm.
    if (controller_->status().state == JointState::kFault) {
      if (!recovering_) {
        recovering_ = true;
        recover_at_us_ = std::max(now_us_, fault_until_us_) + us(0.3);
      }
      if (now_us_ >= recover_at_us_) {
        proto::ArmRequest a;
        a.action = proto::ArmAction::kClearFaults;
        if (send(a, proto::MessageKind::kArmRequest).outcome == joint::FrameOutcome::kAccepted) {
          ++r_->recoveries;
          recovering_ = false;
          arm_and_run();
        } else {
          recover_at_us_ = now_us_ + us(0.2);
        }
      }
      return true;
    }
    recovering_ = false;
    if (rng_.uniform() < kActionsPerSecond * 1e-3) random_action();
    return true;
  }

  void tick() {
    ++r_->ticks;
    plant_->set_valve_commands(valve_[0], valve_[1]);
    plant_->advance(0.001);
    const sim::PlantSensors sensors = plant_->sample();
    joint::TickInputs in = node_->take_tick_inputs(now_us_);
    const joint::TickInputs board = closed_loop::make_tick_inputs(sensors, now_us_);
    in.pressure_fresh = board.pressure_fresh;
    in.pressure_kPa[0] = board.pressure_kPa[0];
    in.pressure_kPa[1] = board.pressure_kPa[1];
    in.imu_fresh = board.imu_fresh;
    in.imu = board.imu;
    const uint32_t encode_errors_before = node_->counters().encode_errors;
    const joint::TickOutputs out = node_->tick(in);
    const uint32_t encode_errors = node_->counters().encode_errors - encode_errors_before;
    const joint::ControllerStatus& s = controller_->status();
    if (!std::isfinite(s.pressure_kPa[0]) || !std::isfinite(s.pressure_kPa[1])) {
      r_->telemetry_dropped_nan_measurement += encode_errors;  // the status echoes a NaN sensor reading
    }
    drain();
    valve_[0] = out.valve_command[0];
    valve_[1] = out.valve_command[1];
    if (out.mpc_ran) ++r_->mpc_ticks;
    check(out);
  }

  void report(const std::string& what) {
    if (r_->unexpected.size() < kMaxReported) r_->unexpected.push_back({static_cast<double>(now_us_) * 1e-6, what});
  }

  void check(const joint::TickOutputs& out) {
    const joint::ControllerStatus& s = controller_->status();
    const joint::ControllerConfig& c = controller_->config();
    const char* non_finite = nullptr;
    for (float v : out.valve_command) {
      if (!std::isfinite(v)) non_finite = "valve_command";
      if (!(v >= -1.0f && v <= 1.0f)) ++r_->valve_out_of_range;
    }
    const std::pair<const char*, float> values[] = {
        {"theta_rad", s.theta_rad},
        {"thetadot_rad_per_s", s.thetadot_rad_per_s},
        {"gyro_bias_rad_per_s", s.gyro_bias_rad_per_s},
        {"disturbance_rad", s.disturbance_rad},
        {"pressure_kPa[0]", s.pressure_kPa[0]},
        {"pressure_kPa[1]", s.pressure_kPa[1]},
        {"desired_pressure_kPa[0]", s.desired_pressure_kPa[0]},
        {"desired_pressure_kPa[1]", s.desired_pressure_kPa[1]},
        {"theta_goal_rad", s.theta_goal_rad},
        {"stiffness_pressure_kPa", s.stiffness_pressure_kPa}};
    // The measured pressures are the sensor's readings as handed over: NaN while a sensor_nan fault is on.
    const bool fault_on = now_us_ < fault_until_us_ + us(kGrace_s);
    for (const auto& [name, v] : values) {
      const bool measured = name == values[4].first || name == values[5].first;
      if (!std::isfinite(v) && !(measured && fault_on)) non_finite = name;
    }
    if (non_finite != nullptr) {
      if (r_->nan_ticks == 0) report(std::string("non-finite ") + non_finite);
      ++r_->nan_ticks;
    }
    const bool latched = s.latched_faults != 0;
    if (latched && !latched_before_) {
      ++r_->latches;
      if (now_us_ <= cause_until_us_) {
        ++r_->explained_latches;
      } else {
        ++r_->unexpected_faults;
        report("fault latched without a cause, bits " + std::to_string(s.latched_faults) + ", state " +
               std::to_string(static_cast<int>(s.state)) + ", mode " + std::to_string(static_cast<int>(s.mode)) +
               ", measured " + std::to_string(s.pressure_kPa[0]) + "/" + std::to_string(s.pressure_kPa[1]) +
               " kPa, desired " + std::to_string(s.desired_pressure_kPa[0]) + "/" +
               std::to_string(s.desired_pressure_kPa[1]) + recent());
      }
    }
    latched_before_ = latched;
    const bool vented = out.valve_command[0] == -1.0f && out.valve_command[1] == -1.0f;
    if (latched && !vented && s.latched_faults != joint::kFaultMpcTrouble) ++r_->unsafe_after_latch;
    if (s.state == JointState::kClosedLoop) {
      const double eps = 1e-3 * (c.mpc_limits.pressure_max_kPa - c.mpc_limits.pressure_min_kPa) + 1e-3;
      for (float p : out.desired_pressure_kPa) {
        const double pd = static_cast<double>(p);
        if (!(pd >= c.mpc_limits.pressure_min_kPa - eps && pd <= c.mpc_limits.pressure_max_kPa + eps)) {
          if (r_->desired_out_of_limits == 0) report("desired pressure " + std::to_string(pd) + " kPa outside the limits");
          ++r_->desired_out_of_limits;
        }
      }
    }
    const sim::PlantTruth truth = plant_->truth();
    for (double p_Pa : truth.pressure_Pa) {
      const double p = p_Pa * 1e-3;
      r_->peak_pressure_kPa = std::fmax(r_->peak_pressure_kPa, p);
      if (!fault_on) {
        r_->peak_pressure_no_fault_kPa = std::fmax(r_->peak_pressure_no_fault_kPa, p);
        if (p > r_->over_pressure_limit_kPa) {
          if (r_->pressure_over_limit == 0) report("pressure " + std::to_string(p) + " kPa above the limit");
          ++r_->pressure_over_limit;
        }
      }
    }
  }

  void mismatch(const char* what, uint64_t node_value, uint64_t soak_value) {
    if (node_value == soak_value) return;
    ++r_->counter_mismatches;
    r_->mismatches.push_back(std::string(what) + ": node " + std::to_string(node_value) + ", soak " +
                             std::to_string(soak_value));
  }

  void finish() {
    const joint::JointNodeCounters& n = node_->counters();
    const joint::ControllerStatus& s = controller_->status();
    r_->simulated_s = static_cast<double>(r_->ticks) * 1e-3;
    r_->heartbeats_expected = (r_->ticks + 99) / 100;  // the first tick announces the joint, then every 100 ms
    r_->refused_ticks = s.refused_ticks;
    mismatch("frames_received", n.frames_received, r_->frames_given);
    mismatch("commands_accepted", n.commands_accepted, r_->accepted_operator_commands);
    mismatch("commands_refused", n.commands_refused, r_->outcome_refused);
    mismatch("malformed_frames", n.malformed_frames, r_->outcome_malformed);
    mismatch("unknown_frames", n.unknown_frames, r_->outcome_unknown);
    mismatch("ignored_frames", n.ignored_frames, r_->outcome_ignored);
    mismatch("wrong_bus_frames", n.wrong_bus_frames, r_->outcome_wrong_bus);
    mismatch("acks_sent", n.acks_sent, r_->acks);
    mismatch("param_requests", n.param_requests, r_->param_responses);
    mismatch("ticks", n.ticks, r_->ticks);
    mismatch("tx_overflows", n.tx_overflows, 0);
    mismatch("encode_errors", n.encode_errors, r_->telemetry_dropped_nan_measurement);
    mismatch("mpc_solves", s.mpc_solves, r_->mpc_ticks);
  }

  const RunContext& ctx_;
  SoakResult* r_;
  sim::Rng rng_;
  sim::PlantParams plant_params_;
  std::unique_ptr<sim::Plant> plant_;
  std::unique_ptr<joint::JointController> controller_;
  std::unique_ptr<joint::JointNode> node_;
  joint::ControllerConfig boot_config_;
  static constexpr std::size_t kMaxParams = 128;  // above joint::parameter_count() (checked by the soak test)
  float boot_params_[kMaxParams] = {};
  uint64_t now_us_ = 0;
  uint64_t next_fault_us_ = 0, next_stop_us_ = 0, next_silence_us_ = 0;
  uint64_t silence_until_us_ = 0, flood_until_us_ = 0, fault_until_us_ = 0;
  uint64_t cause_until_us_ = 0;
  bool recovering_ = false;
  uint64_t recover_at_us_ = 0;
  bool latched_before_ = false;
  proto::ParamStatus last_param_status_ = proto::ParamStatus::kOk;
  static constexpr std::size_t kTrace = 12;
  std::string trace_[kTrace];
  std::size_t trace_next_ = 0;
  float valve_[2] = {-1.0f, -1.0f};
};

}  // namespace

bool run_soak(const RunContext& ctx, double hours, SoakResult* result, std::string* error) {
  *result = SoakResult{};
  if (!(hours > 0.0) || hours > 1000.0) {
    *error = "soak hours must be in (0, 1000]";
    return false;
  }
  auto soak = std::make_unique<Soak>(ctx, result);
  if (!soak->setup(error)) return false;
  return soak->run(static_cast<uint64_t>(hours * 3.6e6 + 0.5), error);
}

bool run_soak_experiment(const RunContext& ctx, JsonObject* summary, std::string* error) {
  SoakResult r;
  if (!run_soak(ctx, ctx.soak_hours, &r, error)) return false;
  std::vector<JsonObject> unexpected;
  for (const SoakEvent& e : r.unexpected) {
    JsonObject o;
    o.number("t_s", e.t_s).text("what", e.what);
    unexpected.push_back(o);
  }
  std::vector<JsonObject> mismatches;
  for (const std::string& m : r.mismatches) {
    JsonObject o;
    o.text("what", m);
    mismatches.push_back(o);
  }
  auto n = [](uint64_t v) { return static_cast<long long>(v); };
  summary->number("hours", ctx.soak_hours)
      .number("simulated_s", r.simulated_s)
      .integer("ticks", n(r.ticks))
      .boolean("pass", r.pass())
      .integer("unexpected_faults", n(r.unexpected_faults))
      .integer("nan_ticks", n(r.nan_ticks))
      .integer("valve_out_of_range", n(r.valve_out_of_range))
      .integer("unsafe_after_latch", n(r.unsafe_after_latch))
      .integer("pressure_over_limit_ticks", n(r.pressure_over_limit))
      .integer("desired_out_of_limits", n(r.desired_out_of_limits))
      .integer("armed_param_set_accepted", n(r.armed_param_set_accepted))
      .integer("counter_mismatches", n(r.counter_mismatches))
      .integer("refused_ticks", n(r.refused_ticks))
      .number("over_pressure_limit_kPa", r.over_pressure_limit_kPa)
      .number("peak_pressure_kPa", r.peak_pressure_kPa)
      .number("peak_pressure_without_plant_fault_kPa", r.peak_pressure_no_fault_kPa)
      .integer("frames_given", n(r.frames_given))
      .integer("valid_commands", n(r.valid_commands))
      .integer("garbage_frames", n(r.garbage_frames))
      .integer("floods", n(r.floods))
      .integer("flood_frames", n(r.flood_frames))
      .integer("param_sets_armed", n(r.param_sets_armed))
      .integer("param_sets_disarmed", n(r.param_sets_disarmed))
      .integer("param_sets_disarmed_accepted", n(r.param_sets_disarmed_accepted))
      .integer("param_gets", n(r.param_gets))
      .integer("emergency_stops", n(r.emergency_stops))
      .integer("operator_silences", n(r.operator_silences))
      .integer("plant_faults", n(r.plant_faults))
      .integer("latches", n(r.latches))
      .integer("explained_latches", n(r.explained_latches))
      .integer("recoveries", n(r.recoveries))
      .integer("acks", n(r.acks))
      .integer("acks_expected", n(r.acks_expected))
      .integer("param_responses", n(r.param_responses))
      .integer("param_responses_expected", n(r.param_responses_expected))
      .integer("heartbeats", n(r.heartbeats))
      .integer("heartbeats_expected", n(r.heartbeats_expected))
      .integer("telemetry_frames", n(r.telemetry_frames))
      .integer("version_replies", n(r.version_replies))
      .integer("undecodable_tx", n(r.undecodable_tx))
      .integer("telemetry_dropped_nan_measurement", n(r.telemetry_dropped_nan_measurement))
      .integer("mpc_solves", n(r.mpc_ticks))
      .integer("outcome_accepted", n(r.outcome_accepted))
      .integer("outcome_refused", n(r.outcome_refused))
      .integer("outcome_malformed", n(r.outcome_malformed))
      .integer("outcome_unknown", n(r.outcome_unknown))
      .integer("outcome_ignored", n(r.outcome_ignored))
      .integer("outcome_wrong_bus", n(r.outcome_wrong_bus))
      .objects("unexpected", unexpected)
      .objects("mismatches", mismatches);
  if (!r.pass()) {
    // The caller writes summary.json only for a run that passed: write it here, with what was found.
    std::ofstream(ctx.out_dir + "/summary.json") << summary->dump() << "\n";
    *error = "the soak found unexplained events (" + ctx.out_dir + "/summary.json: unexpected, mismatches)";
    return false;
  }
  return true;
}

}  // namespace softjoint::experiments
