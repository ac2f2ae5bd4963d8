#include "lockstep.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <memory>

#include "sensor_inputs.hpp"
#include "softjoint/joint/operator_command.hpp"

namespace softjoint::closed_loop {

namespace proto = protocol;

proto::Message operator_message(const OperatorEvent& e, uint8_t node) {
  proto::Message m;
  m.node = node;
  switch (e.action) {
    case OperatorAction::kArm:
    case OperatorAction::kDisarm:
    case OperatorAction::kResetFaults:
      m.kind = proto::MessageKind::kArmRequest;
      m.arm_request.action = e.action == OperatorAction::kArm      ? proto::ArmAction::kArm
                             : e.action == OperatorAction::kDisarm ? proto::ArmAction::kDisarm
                                                                   : proto::ArmAction::kClearFaults;
      break;
    case OperatorAction::kSetMode:
      // Any number: the state machine refuses one that is no mode (the bus's encoder refuses it earlier).
      m.kind = proto::MessageKind::kSetMode;
      m.set_mode.mode = static_cast<proto::ControlMode>(e.mode);
      break;
    case OperatorAction::kSetSetpoint:
      m.kind = proto::MessageKind::kSetpoint;
      m.setpoint.theta_goal_rad = e.theta_goal_rad;
      m.setpoint.stiffness_pressure_kPa = e.stiffness_pressure_kPa;
      break;
    case OperatorAction::kSetSetpointStiffness:
      m.kind = proto::MessageKind::kSetpointStiffness;
      m.setpoint_stiffness.theta_goal_rad = e.theta_goal_rad;
      m.setpoint_stiffness.stiffness_Nm_per_rad = e.stiffness_Nm_per_rad;
      break;
    case OperatorAction::kDirectPressures:
      m.kind = proto::MessageKind::kDirectPressure;
      m.direct_pressure.pressure_d0_kPa = e.p_d0_kPa;
      m.direct_pressure.pressure_d1_kPa = e.p_d1_kPa;
      break;
    case OperatorAction::kEmergencyStop:
      m.kind = proto::MessageKind::kEmergencyStop;
      break;
  }
  return m;
}

joint::CommandStatus apply_operator_event(joint::JointController* c, const OperatorEvent& e, uint64_t now_us) {
  joint::CommandStatus status = joint::CommandStatus::kRefusedInvalidMode;  // not an OperatorAction
  joint::apply_operator_command(c, operator_message(e), now_us, &status);
  return status;
}

void apply_operator_alive(joint::JointController* c, uint64_t now_us) {
  proto::Message m;
  m.kind = proto::MessageKind::kOperatorHeartbeat;
  joint::CommandStatus status = joint::CommandStatus::kAccepted;
  joint::apply_operator_command(c, m, now_us, &status);
}

bool make_plant_params(const Scenario& scenario, const std::string& plant_file, sim::PlantParams* out,
                       std::string* error) {
  sim::PlantParams p;
  if (!sim::load_plant_params(plant_file, &p, error)) return false;
  if (!sim::apply_plant_overrides(scenario.plant_overrides, &p, error)) return false;
  if (!sim::validate_plant_params(p, error)) return false;
  *out = p;
  return true;
}

bool run_lockstep(const Scenario& scenario, const sim::PlantParams& plant_params, ControllerEndpoint* endpoint,
                  RunLog* log, std::string* error) {
  if (!validate_scenario(scenario, error)) return false;
  log->scenario = scenario.name;
  log->seed = scenario.seed;
  log->rows.clear();
  log->refusals.clear();
  // The plant holds its state on the heap: a Plant is large (queues), and loops may run nested.
  auto plant = std::make_unique<sim::Plant>(plant_params, scenario.seed);
  const uint64_t ticks = static_cast<uint64_t>(std::llround(scenario.duration_s * 1000.0));
  log->rows.reserve(static_cast<std::size_t>(ticks));
  std::size_t next_op = 0;
  std::size_t next_plant = 0;
  float valve[2] = {-1.0f, -1.0f};
  std::deque<sim::PlantSensors> delay_line;
  for (uint64_t k = 0; k < ticks; ++k) {
    const uint64_t now_us = (k + 1) * 1000u;
    if (scenario.heartbeat_period_ticks > 0 && (k + 1) % scenario.heartbeat_period_ticks == 0) {
      endpoint->operator_alive(now_us);
    }
    while (next_op < scenario.operator_events.size() && scenario.operator_events[next_op].at_us <= now_us) {
      const OperatorEvent& e = scenario.operator_events[next_op++];
      const joint::CommandStatus s = endpoint->command(e, now_us);
      if (s != joint::CommandStatus::kAccepted) log->refusals.push_back(Refusal{now_us, e.action, s});
    }
    while (next_plant < scenario.plant_events.size() && scenario.plant_events[next_plant].at_us <= now_us) {
      const PlantEvent& e = scenario.plant_events[next_plant++];
      if (e.action == PlantAction::kExternalTorque) {
        plant->set_external_torque_Nm(e.torque_Nm);
      } else if (!plant->add_fault(e.fault, error)) {
        return false;
      }
    }
    plant->set_valve_commands(valve[0], valve[1]);
    plant->advance(0.001);
    delay_line.push_back(plant->sample());
    sim::PlantSensors seen;  // invalid until the delay line has filled
    if (delay_line.size() > scenario.sensor_delay_ticks) {
      seen = delay_line.front();
      delay_line.pop_front();
    }
    const joint::TickInputs inputs = make_tick_inputs(seen, now_us);
    const joint::TickOutputs out = endpoint->tick(inputs);
    valve[0] = out.valve_command[0];
    valve[1] = out.valve_command[1];

    const sim::PlantTruth truth = plant->truth();
    const joint::ControllerStatus st = endpoint->status();
    LogRow r;
    r.t_s = static_cast<double>(now_us) * 1e-6;
    r.theta_goal_rad = static_cast<double>(st.theta_goal_rad);
    r.stiffness_pressure_kPa = static_cast<double>(st.stiffness_pressure_kPa);
    r.theta_rad = truth.theta_rad;
    r.thetadot_rad_per_s = truth.thetadot_rad_per_s;
    r.theta_estimate_rad = static_cast<double>(st.theta_rad);
    r.thetadot_estimate_rad_per_s = static_cast<double>(st.thetadot_rad_per_s);
    r.gyro_bias_estimate_rad_per_s = static_cast<double>(st.gyro_bias_rad_per_s);
    r.gyro_measured_rad_per_s = static_cast<double>(inputs.imu.gyro_z_rad_per_s);
    for (int i = 0; i < 2; ++i) {
      r.pressure_kPa[i] = truth.pressure_Pa[static_cast<std::size_t>(i)] * 1e-3;
      r.desired_pressure_kPa[i] = static_cast<double>(out.desired_pressure_kPa[i]);
      r.valve_command[i] = static_cast<double>(out.valve_command[i]);
    }
    r.external_torque_Nm = truth.external_torque_Nm;
    r.state = static_cast<int>(st.state);
    r.mode = static_cast<int>(st.mode);
    r.faults = static_cast<int>(st.latched_faults);
    r.mpc_iterations = st.mpc_iterations;
    r.mpc_ran = out.mpc_ran ? 1 : 0;
    log->rows.push_back(r);
  }
  return true;
}

const std::vector<std::string>& log_columns() {
  static const std::vector<std::string> columns = {
      "t_s",        "theta_goal_deg", "stiffness_pressure_kPa", "theta_deg", "thetadot_deg_s", "theta_est_deg",
      "thetadot_est_deg_s", "gyro_bias_est_deg_s", "gyro_deg_s", "p0_kPa",     "p1_kPa",         "pd0_kPa",                "pd1_kPa",   "u0",             "u1",
      "tau_ext_Nm", "state",          "mode",                   "faults",    "mpc_iterations", "mpc_ran"};
  return columns;
}

bool write_log_csv(const RunLog& log, const std::string& path, int decimation, std::string* error) {
  if (decimation < 1) decimation = 1;
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    *error = "cannot write '" + path + "'";
    return false;
  }
  const auto& cols = log_columns();
  for (std::size_t i = 0; i < cols.size(); ++i) std::fprintf(f, "%s%s", i ? "," : "", cols[i].c_str());
  std::fprintf(f, "\n");
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  for (std::size_t i = 0; i < log.rows.size(); i += static_cast<std::size_t>(decimation)) {
    const LogRow& r = log.rows[i];
    std::fprintf(f, "%.3f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.5g,%.5g,%.6g,%d,%d,%d,%d,%d\n", r.t_s,
                 r.theta_goal_rad * kDeg, r.stiffness_pressure_kPa, r.theta_rad * kDeg, r.thetadot_rad_per_s * kDeg,
                 r.theta_estimate_rad * kDeg, r.thetadot_estimate_rad_per_s * kDeg,
                 r.gyro_bias_estimate_rad_per_s * kDeg, r.gyro_measured_rad_per_s * kDeg, r.pressure_kPa[0], r.pressure_kPa[1], r.desired_pressure_kPa[0],
                 r.desired_pressure_kPa[1], r.valve_command[0], r.valve_command[1], r.external_torque_Nm, r.state,
                 r.mode, r.faults, r.mpc_iterations, r.mpc_ran);
  }
  const bool ok = std::fclose(f) == 0;
  if (!ok) *error = "error writing '" + path + "'";
  return ok;
}

bool logs_identical(const RunLog& a, const RunLog& b) {
  if (a.rows.size() != b.rows.size() || a.refusals.size() != b.refusals.size()) return false;
  for (std::size_t i = 0; i < a.rows.size(); ++i) {
    const LogRow& x = a.rows[i];
    const LogRow& y = b.rows[i];
    // Field by field (no memcmp over padding): doubles compared by their bits, so NaN == NaN here.
    const double dx[] = {x.t_s, x.theta_goal_rad, x.stiffness_pressure_kPa, x.theta_rad, x.thetadot_rad_per_s,
                         x.theta_estimate_rad, x.thetadot_estimate_rad_per_s,
                         x.gyro_bias_estimate_rad_per_s, x.gyro_measured_rad_per_s, x.pressure_kPa[0], x.pressure_kPa[1], x.desired_pressure_kPa[0],
                         x.desired_pressure_kPa[1], x.valve_command[0], x.valve_command[1], x.external_torque_Nm};
    const double dy[] = {y.t_s, y.theta_goal_rad, y.stiffness_pressure_kPa, y.theta_rad, y.thetadot_rad_per_s,
                         y.theta_estimate_rad, y.thetadot_estimate_rad_per_s,
                         y.gyro_bias_estimate_rad_per_s, y.gyro_measured_rad_per_s, y.pressure_kPa[0], y.pressure_kPa[1], y.desired_pressure_kPa[0],
                         y.desired_pressure_kPa[1], y.valve_command[0], y.valve_command[1], y.external_torque_Nm};
    if (std::memcmp(dx, dy, sizeof dx) != 0) return false;
    if (x.state != y.state || x.mode != y.mode || x.faults != y.faults || x.mpc_iterations != y.mpc_iterations ||
        x.mpc_ran != y.mpc_ran) {
      return false;
    }
  }
  for (std::size_t i = 0; i < a.refusals.size(); ++i) {
    if (a.refusals[i].at_us != b.refusals[i].at_us || a.refusals[i].action != b.refusals[i].action ||
        a.refusals[i].status != b.refusals[i].status) {
      return false;
    }
  }
  return true;
}

}  // namespace softjoint::closed_loop
