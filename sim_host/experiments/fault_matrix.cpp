// The fault matrix (issue 13): each plant fault of design/PLANT.md and each bus and time fault, injected alone
// into a closed-loop run (4-state MPC holding 20 deg at P_S = 40 kPa), through the JointNode the boards run:
// operator frames go through the codec to on_system_frame, the sensors reach the tick as the board's drivers
// hand them over (firmware/app JointApp), time is the board's tick time.
//
// Per fault: whether the joint detected it (latched a fault), the inner ticks from the tick at which it became
// detectable (its definition, per fault, is in `detectable`) to the first tick in the safe state (latched, valves
// vented), the fault bits, whether any valve command other than the safe one followed the latch, the peak
// pressure and |angle| after the injection, and whether the log is complete (a row per tick, every frame given
// counted by the node). Two rows are disturbances rather than faults of the joint (a push; a supply drop that
// leaves every pressure asked for in reach): they must latch nothing and be ridden out (inside the soft limits,
// back within 2 deg of the goal). The numbers checked are detection and timing only, never tracking.
#include "fault_matrix.hpp"

#include <cmath>
#include <cstdint>
#include <memory>

#include "experiments.hpp"
#include "lockstep.hpp"
#include "plant.hpp"
#include "sensor_inputs.hpp"
#include "softjoint/joint/joint_node.hpp"
#include "softjoint/joint/plant_monitor.hpp"

namespace softjoint::experiments {
namespace {

namespace proto = protocol;
using joint::JointState;

constexpr uint8_t kNode = 1;
constexpr double kFaultAt_s = 0.8;   // the joint holds 20 deg in closed loop by then
constexpr double kRunFor_s = 4.0;    // command timeout (0.5 s), leak window, and the bias window once the joint is still (2.5 s)
constexpr uint64_t kTicks = static_cast<uint64_t>(kRunFor_s * 1000.0 + 0.5);
constexpr uint64_t kFaultTick = static_cast<uint64_t>(kFaultAt_s * 1000.0 + 0.5);
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
// A disturbance is ridden out when the angle stays inside the MPC's soft limits (75 deg) and is back within
// this of its goal at the end of the run.
constexpr double kRecoveredWithin_deg = 2.0;
constexpr double kSoftLimit_rad = 1.309;

enum class Kind { kPlant, kOperatorSilent, kPlantSilent, kFlood, kBusOff, kClockBack, kClockForward };

// When a fault becomes detectable, judged from what the controller is handed (never from its own state).
enum class Detectable {
  kNever,              // no supervisor check watches it
  kAtInjection,        // the first tick that sees it (NaN, a bad tick time)
  kOverPressure,       // the first tick whose measured pressure exceeds supervisor.over_pressure_kPa
  kSensorAge,          // the first tick at which the newest pressure or IMU sample is older than max_sensor_age_s
  kCommandAge,         // the first tick at which the operator's last frame is older than command_timeout_s
  kMonitor,            // the first tick at which the plant monitor's criterion for `monitor_bit` holds on the
                       // samples handed over and the valve commands in force (a second monitor, run here)
  kNotAFault,          // a disturbance of the joint, not a fault of it: must be ridden out, not latched
};

struct FaultCase {
  const char* name;
  Kind kind;
  sim::FaultEvent fault;  // kPlant
  Detectable detectable;
  const char* why;        // what "detectable" means here, or why nothing watches it
  uint16_t monitor_bit = 0;                 // kMonitor: the detector's FaultBit
  float stiffness_pressure_kPa = 40.0f;     // the P_S the joint holds 20 deg at
};

sim::FaultEvent plant_fault(sim::FaultType type, int channel, double magnitude, double duration_s = 10.0) {
  sim::FaultEvent f;
  f.type = type;
  f.channel = channel;
  f.start_s = kFaultAt_s;
  f.duration_s = duration_s;
  f.magnitude = magnitude;
  return f;
}

std::vector<FaultCase> fault_cases() {
  using T = sim::FaultType;
  using D = Detectable;
  return {
      {"valve_stuck_filling", Kind::kPlant, plant_fault(T::kValveStuck, 0, 1.0), D::kOverPressure,
       "spool 0 held fully open to supply: detectable once the measured pressure passes over_pressure_kPa"},
      {"valve_stuck_closed", Kind::kPlant, plant_fault(T::kValveStuck, 0, 0.0), D::kMonitor,
       "spool 0 held closed: detectable once the loop asks for air that does not come -- the mean command over "
       "monitor.leak_window_s beyond monitor.leak_command with the pressure holding (leak bit), or a command "
       "beyond monitor.response_command for response_settle_s + response_window_s without the pressure moving "
       "(pressure_response bit); judged by a second plant monitor on the samples and commands handed over",
       joint::kFaultLeak | joint::kFaultPressureResponse},
      {"valve_leak", Kind::kPlant, plant_fault(T::kValveLeak, 0, 0.3), D::kMonitor,
       "an always-open vent of 0.3 C on bladder 0, which the pressure loop makes up for: detectable once the mean "
       "command over monitor.leak_window_s exceeds monitor.leak_command while the pressure holds within "
       "monitor.leak_max_change_kPa and the gyro stays under monitor.leak_still_rate_rad_per_s",
       joint::kFaultLeak | joint::kFaultPressureResponse},
      {"burst_bladder", Kind::kPlant, plant_fault(T::kBurstBladder, 1, 3.0), D::kMonitor,
       "a 3 C hole in bladder 1, pressure 1 cannot build: detectable once the fill command has been beyond "
       "monitor.response_command for response_settle_s and then response_window_s more with pressure 1 rising "
       "less than response_min_change_kPa (or the leak criterion, whichever first)",
       joint::kFaultLeak | joint::kFaultPressureResponse},
      {"pressure_dropout", Kind::kPlant, plant_fault(T::kSensorDropout, 0, 0.0), D::kSensorAge,
       "pressure sensor 0 stops: detectable once its newest sample is older than max_sensor_age_s"},
      {"gyro_dropout", Kind::kPlant, plant_fault(T::kSensorDropout, 2, 0.0), D::kSensorAge,
       "the gyro stops: detectable once the newest IMU sample is older than max_sensor_age_s"},
      {"pressure_freeze", Kind::kPlant, plant_fault(T::kSensorFreeze, 1, 0.0), D::kMonitor,
       "sensor 1 repeats its last value, flagged valid: detectable at the monitor.frozen_samples-th bit-identical "
       "reading in a row",
       joint::kFaultSensorFrozen},
      {"pressure_drift", Kind::kPlant, plant_fault(T::kSensorDrift, 0, 200000.0), D::kOverPressure,
       "sensor 0 drifts up 200 kPa/s: detectable once the reading passes over_pressure_kPa, or once the loop's "
       "vent command leaves the (falsely) rising reading unmoved by the pressure-response criterion, whichever first",
       joint::kFaultLeak | joint::kFaultPressureResponse},
      {"pressure_nan", Kind::kPlant, plant_fault(T::kSensorNaN, 0, 0.0), D::kAtInjection,
       "sensor 0 reads NaN: detectable in the first tick that is handed it"},
      {"accel_nan", Kind::kPlant, plant_fault(T::kSensorNaN, 3, 0.0), D::kAtInjection,
       "the accelerometer reads NaN: detectable in the first tick that is handed it"},
      {"gyro_bias_step", Kind::kPlant, plant_fault(T::kGyroBiasStep, 0, 0.5), D::kMonitor,
       "gyro bias +0.5 rad/s: detectable at the end of the first monitor.bias_window_s window with the joint still "
       "(gyro spread under max_still_spread_rad_per_s, accelerometer within accel_norm_tolerance of g) whose mean "
       "gyro reading differs from the accelerometer angle's rate by more than gyro_bias_max_rad_per_s",
       joint::kFaultGyroBias},
      {"supply_drop", Kind::kPlant, plant_fault(T::kSupplyDrop, 0, 100000.0), D::kNotAFault,
       "supply 100 kPa lower (72 kPa gauge left) while the joint holds at P_S 40 kPa: every pressure asked for "
       "is below what is left, the valves fill more slowly (as a valve of 0.45 C would at 40 kPa, inside the "
       "conductance spread the controller must work with) and the joint holds; nothing is wrong yet. Checked: no "
       "latch, the joint within 2 deg of its goal at the end. The same drop under load is the next row"},
      {"supply_drop_loaded", Kind::kPlant, plant_fault(T::kSupplyDrop, 0, 100000.0), D::kMonitor,
       "supply 100 kPa lower while the joint holds at P_S 90 kPa (bladders above what the supply has left, so a "
       "fill command vents into the supply): detectable by the pressure-response or leak criterion, as for the "
       "burst bladder",
       joint::kFaultLeak | joint::kFaultPressureResponse, 90.0f},
      {"torque_pulse", Kind::kPlant, plant_fault(T::kExternalTorquePulse, 0, 3.0, 0.1), D::kNotAFault,
       "a 3 N m, 0.1 s push: a disturbance the controller rejects, not a fault of the joint, and from the "
       "sensors indistinguishable from a contact the joint is meant to meet. Checked: no latch, the angle within "
       "the soft limits, back within 2 deg of the goal at the end of the run"},
      {"operator_silent", Kind::kOperatorSilent, {}, D::kCommandAge,
       "no operator frame after the injection: detectable once the last is older than command_timeout_s"},
      {"plant_silent", Kind::kPlantSilent, {}, D::kSensorAge,
       "no pressure or IMU sample after the injection: detectable once the newest is older than max_sensor_age_s"},
      {"bus_flood", Kind::kFlood, {}, D::kCommandAge,
       "id 0x000 frames take every slot of the system bus (1 Mbit/s, 8 frames a tick) and the operator's lose "
       "arbitration: detectable once the operator's last frame is older than command_timeout_s"},
      {"bus_off", Kind::kBusOff, {}, D::kCommandAge,
       "the system bus controller goes bus-off (no frame in or out, as the stm32 bxCAN with automatic recovery "
       "off): detectable once the operator's last frame is older than command_timeout_s"},
      {"clock_step_back", Kind::kClockBack, {}, D::kAtInjection,
       "the tick time steps back 0.5 s and runs on from there: detectable at the first tick stamped earlier"},
      {"clock_step_forward", Kind::kClockForward, {}, D::kAtInjection,
       "the tick time jumps 1 s ahead and runs on from there: detectable at the first tick stamped too late"},
  };
}

template <typename M>
bool frame_of(const M& message, proto::CanFrame* f) {
  return proto::encode(kNode, message, f) == proto::EncodeStatus::kOk;
}

bool run_case(const RunContext& ctx, const FaultCase& fc, FaultRow* row, std::string* error) {
  sim::PlantParams params;
  closed_loop::Scenario scenario;
  scenario.plant_overrides = ctx.plant_overrides;
  if (!closed_loop::make_plant_params(scenario, ctx.plant_file, &params, error)) return false;
  auto plant = std::make_unique<sim::Plant>(params, ctx.seed);
  if (fc.kind == Kind::kPlant && !plant->add_fault(fc.fault, error)) return false;
  auto controller = std::make_unique<joint::JointController>();
  auto node = std::make_unique<joint::JointNode>(controller.get());
  joint::JointNodeSettings settings;
  settings.node_id = kNode;
  if (node->boot(ctx.controller, settings) != joint::ConfigError::kOk) {
    *error = "the controller refused the configuration";
    return false;
  }
  const joint::ControllerConfig& cfg = controller->config();
  const double over_kPa = static_cast<double>(cfg.supervisor.over_pressure_kPa);
  const uint64_t max_age_us = static_cast<uint64_t>(static_cast<double>(cfg.supervisor.max_sensor_age_s) * 1e6);
  const uint64_t timeout_us = static_cast<uint64_t>(static_cast<double>(cfg.supervisor.command_timeout_s) * 1e6);

  uint32_t frames_given = 0;
  uint64_t rows = 0;
  uint64_t last_operator_us = 0;      // the operator's last frame the joint received (plant truth of the bus)
  uint64_t last_pressure_us = 0, last_imu_us = 0;
  float valve[2] = {-1.0f, -1.0f};
  std::optional<uint64_t> latched_at;
  joint::PlantMonitorState oracle;  // kMonitor: the detector's criterion, judged apart from the joint's own
  double goal_rad = 0.0;
  auto operator_frame = [&](const proto::CanFrame& f, uint64_t now_us, bool delivered) {
    if (!delivered) return;
    ++frames_given;
    node->on_system_frame(f, now_us);
    last_operator_us = now_us;
  };
  for (uint64_t k = 0; k < kTicks; ++k) {
    const uint64_t sim_us = (k + 1) * 1000u;
    const bool after = k >= kFaultTick;
    uint64_t now_us = sim_us;  // the board's tick time
    if (after && fc.kind == Kind::kClockBack) now_us -= 500000u;
    if (after && fc.kind == Kind::kClockForward) now_us += 1000000u;
    const bool bus_up = !(after && (fc.kind == Kind::kBusOff || fc.kind == Kind::kFlood));
    const bool operator_talks = !(after && fc.kind == Kind::kOperatorSilent);
    if (after && fc.kind == Kind::kFlood) {
      proto::CanFrame flood;
      flood.id = 0x000;
      flood.dlc = 8;
      for (int i = 0; i < 8; ++i) {
        ++frames_given;
        node->on_system_frame(flood, now_us);
      }
    }
    // The operator: arm at 50 ms, the MPC at 60 ms, 20 deg at P_S 40 kPa, a heartbeat every 100 ms.
    proto::CanFrame f;
    if (operator_talks) {
      if (k + 1 == 50) {
        proto::ArmRequest a;
        a.action = proto::ArmAction::kArm;
        if (frame_of(a, &f)) operator_frame(f, now_us, bus_up);
      } else if (k + 1 == 60) {
        proto::SetMode m;
        m.mode = proto::ControlMode::kMpc;
        if (frame_of(m, &f)) operator_frame(f, now_us, bus_up);
        proto::Setpoint s;
        s.theta_goal_rad = 0.349066f;
        s.stiffness_pressure_kPa = fc.stiffness_pressure_kPa;
        if (frame_of(s, &f)) operator_frame(f, now_us, bus_up);
      } else if ((k + 1) % 100 == 0 && frame_of(proto::OperatorHeartbeat{}, &f)) {
        operator_frame(f, now_us, bus_up);
      }
    }
    plant->set_valve_commands(valve[0], valve[1]);
    plant->advance(0.001);
    sim::PlantSensors sensors = plant->sample();
    if (after && fc.kind == Kind::kPlantSilent) {
      sensors.pressure_valid = {false, false};
      sensors.gyro_valid = sensors.accel_valid = false;
    }
    joint::TickInputs in = node->take_tick_inputs(now_us);
    const joint::TickInputs board = closed_loop::make_tick_inputs(sensors, now_us);
    in.pressure_fresh = board.pressure_fresh;
    in.pressure_kPa[0] = board.pressure_kPa[0];
    in.pressure_kPa[1] = board.pressure_kPa[1];
    in.imu_fresh = board.imu_fresh;
    in.imu = board.imu;
    if (in.pressure_fresh) last_pressure_us = sim_us;
    if (in.imu_fresh) last_imu_us = sim_us;
    joint::PlantMonitorInputs mi;
    mi.dt_s = static_cast<float>(cfg.inner_period_s);
    mi.pressure_fresh = in.pressure_fresh;
    mi.pressure_kPa[0] = in.pressure_kPa[0];
    mi.pressure_kPa[1] = in.pressure_kPa[1];
    mi.imu_fresh = in.imu_fresh;
    mi.imu = in.imu;
    mi.lever_arm_m = cfg.filter.lever_arm_m;
    mi.valve_command[0] = valve[0];  // in force since the last tick
    mi.valve_command[1] = valve[1];
    const uint16_t oracle_bits = joint::plant_monitor_update(cfg.supervisor.monitor, mi, &oracle);
    const joint::TickOutputs out = node->tick(in);
    valve[0] = out.valve_command[0];
    valve[1] = out.valve_command[1];
    while (node->pop_tx(&f)) {
    }
    ++rows;

    const joint::ControllerStatus& st = controller->status();
    if (after && !row->detectable_tick) {
      bool now_detectable = false;
      switch (fc.detectable) {
        case Detectable::kNever: break;
        case Detectable::kNotAFault: break;
        case Detectable::kMonitor: break;  // below
        case Detectable::kAtInjection:
          now_detectable = fc.kind != Kind::kPlant || !std::isfinite(in.pressure_kPa[0]) ||
                           !std::isfinite(in.pressure_kPa[1]) || !std::isfinite(in.imu.accel_x_m_per_s2) ||
                           !std::isfinite(in.imu.accel_y_m_per_s2) || !std::isfinite(in.imu.gyro_z_rad_per_s);
          break;
        case Detectable::kOverPressure:
          now_detectable = in.pressure_fresh && (static_cast<double>(in.pressure_kPa[0]) > over_kPa ||
                                                 static_cast<double>(in.pressure_kPa[1]) > over_kPa);
          break;
        case Detectable::kSensorAge:
          now_detectable = sim_us - last_pressure_us > max_age_us || sim_us - last_imu_us > max_age_us;
          break;
        case Detectable::kCommandAge: now_detectable = sim_us - last_operator_us > timeout_us; break;
      }
      // A monitor criterion counts for any fault that lists one (the drift trips the pressure response first).
      if ((oracle_bits & fc.monitor_bit) != 0) now_detectable = true;
      if (now_detectable) row->detectable_tick = k;
    }
    const bool vented = out.valve_command[0] == -1.0f && out.valve_command[1] == -1.0f;
    if (st.state == JointState::kFault) {
      if (!latched_at) {
        latched_at = k;
        row->first_faults = st.latched_faults;
      }
      if (!vented && st.latched_faults != joint::kFaultMpcTrouble) row->unsafe_after_latch = true;
      if (vented && after && !row->safe_tick) {
        row->safe_tick = k;
        row->error_at_safe_rad = std::fabs(plant->truth().theta_rad - static_cast<double>(st.theta_goal_rad));
      }
    }
    if (after) {
      const sim::PlantTruth truth = plant->truth();
      for (double p_Pa : truth.pressure_Pa) row->peak_pressure_kPa = std::fmax(row->peak_pressure_kPa, p_Pa * 1e-3);
      row->peak_abs_theta_rad = std::fmax(row->peak_abs_theta_rad, std::fabs(truth.theta_rad));
      row->end_error_rad = std::fabs(truth.theta_rad - goal_rad);
    }
    goal_rad = static_cast<double>(st.theta_goal_rad);
  }
  const joint::ControllerStatus& final_status = controller->status();
  row->faults = final_status.latched_faults;
  // Detected: latched after the injection (a latch before it would be a false alarm, reported as such).
  row->detected = latched_at && *latched_at >= kFaultTick;
  row->log_complete = rows == kTicks && node->counters().frames_received == frames_given &&
                      node->counters().ticks == kTicks;
  if (latched_at && *latched_at < kFaultTick) {
    *error = std::string(fc.name) + ": a fault latched before the injection (bits " +
             std::to_string(final_status.latched_faults) + ")";
    return false;
  }
  return true;
}

std::optional<double> tick_time_s(std::optional<uint64_t> tick) {
  if (!tick) return std::nullopt;
  return static_cast<double>(*tick + 1) * 1e-3;
}

}  // namespace

bool run_fault_matrix(const RunContext& ctx, std::vector<FaultRow>* rows, std::string* error) {
  rows->clear();
  for (const FaultCase& fc : fault_cases()) {
    FaultRow r;
    r.name = fc.name;
    r.supervised = fc.detectable != Detectable::kNever && fc.detectable != Detectable::kNotAFault;
    r.expect_detection = fc.detectable != Detectable::kNotAFault;
    r.detectable = fc.why;
    if (!run_case(ctx, fc, &r, error)) return false;
    if (r.detected && r.detectable_tick && r.safe_tick) {
      // Negative: safe before the nominal definition said it was detectable (another check saw it first).
      r.ticks_to_safe_state = static_cast<long long>(*r.safe_tick) - static_cast<long long>(*r.detectable_tick);
    }
    rows->push_back(r);
  }
  return true;
}

bool run_faults(const RunContext& ctx, JsonObject* summary, std::string* error) {
  std::vector<FaultRow> rows;
  if (!run_fault_matrix(ctx, &rows, error)) return false;
  std::vector<JsonObject> objects;
  int undetected = 0;
  int undetected_supervised = 0;
  int disturbances_latched = 0;      // a disturbance (not a fault of the joint) that latched: a false alarm
  int disturbances_not_recovered = 0;
  long long max_ticks = 0;
  bool all_safe = true;
  bool all_complete = true;
  for (const FaultRow& r : rows) {
    const bool recovered = r.end_error_rad * kRadToDeg < kRecoveredWithin_deg && r.peak_abs_theta_rad < kSoftLimit_rad;
    if (!r.expect_detection) {
      if (r.detected) ++disturbances_latched;
      if (!recovered) ++disturbances_not_recovered;
    } else if (!r.detected) {
      ++undetected;
      if (r.supervised) ++undetected_supervised;
    }
    std::optional<double> from_injection;
    if (r.safe_tick) from_injection = static_cast<double>(*r.safe_tick - kFaultTick);
    if (r.ticks_to_safe_state && *r.ticks_to_safe_state > max_ticks) max_ticks = *r.ticks_to_safe_state;
    all_safe = all_safe && !r.unsafe_after_latch;
    all_complete = all_complete && r.log_complete;
    std::optional<double> ticks;
    if (r.ticks_to_safe_state) ticks = static_cast<double>(*r.ticks_to_safe_state);
    JsonObject o;
    o.text("name", r.name)
        .boolean("supervised", r.supervised)
        .boolean("expect_detection", r.expect_detection)
        .text("detectable", r.detectable)
        .boolean("detected", r.detected)
        .number("ticks_to_safe_state", ticks)
        .number("detectable_at_s", tick_time_s(r.detectable_tick))
        .number("safe_at_s", tick_time_s(r.safe_tick))
        .number("ticks_from_injection_to_safe_state", from_injection)
        .integer("first_fault_bits", r.first_faults)
        .integer("fault_bits", r.faults)
        .boolean("only_safe_commands_after_latch", !r.unsafe_after_latch)
        .number("peak_pressure_kPa", r.peak_pressure_kPa)
        .number("peak_abs_theta_deg", r.peak_abs_theta_rad * kRadToDeg)
        .number("error_at_safe_state_deg", r.error_at_safe_rad * kRadToDeg)
        .number("end_error_deg", r.end_error_rad * kRadToDeg)
        .boolean("recovered", recovered)
        .boolean("log_complete", r.log_complete);
    objects.push_back(o);
  }
  summary->number("fault_at_s", kFaultAt_s)
      .number("run_s", kRunFor_s)
      .objects("faults", objects)
      .integer("undetected", undetected)
      .integer("undetected_supervised", undetected_supervised)
      .integer("disturbances_latched", disturbances_latched)
      .integer("disturbances_not_recovered", disturbances_not_recovered)
      .integer("max_ticks_to_safe_state", max_ticks)
      .boolean("only_safe_commands_after_latch", all_safe)
      .boolean("logs_complete", all_complete);
  return true;
}

}  // namespace softjoint::experiments
