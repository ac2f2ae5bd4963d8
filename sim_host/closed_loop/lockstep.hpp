#pragma once
// The closed loop in one process: plant + controller in lockstep, no bus, no clock.
//
// THE canonical tick order (the bus version must reproduce it exactly). For tick k = 0, 1, ..., K - 1 with
// K = round(duration_s * 1000):
//   1. now_us = (k + 1) * 1000
//   2. if heartbeat_period_ticks > 0 and (k + 1) % heartbeat_period_ticks == 0: endpoint.operator_alive(now_us)
//   3. every operator event with at_us <= now_us not yet applied, in list order: endpoint.command(event, now_us)
//      (a refused command is recorded in RunLog::refusals, never fatal);
//      every plant event with at_us <= now_us not yet applied, in list order: plant.set_external_torque_Nm or
//      plant.add_fault
//   4. plant.set_valve_commands(last valve commands)   (before tick 0: both -1, the controller's vent default)
//   5. plant.advance(0.001)
//   6. the plant's sample enters the sensor delay line; the sample sensor_delay_ticks ticks old leaves it
//      (invalid PlantSensors{} until the line has filled): inputs = make_tick_inputs(that sample, now_us)
//   7. outputs = endpoint.tick(inputs); the valve commands are remembered for step 4 of the next tick
//   8. one LogRow: t = now_us * 1e-6, the controller's goal, the plant's truth, the controller's status, outputs
// So the valve command computed in tick k acts on the plant during tick k + 1: one tick of actuation latency,
// as on the real board (the command is written after the sample is taken).

#include <cstdint>
#include <string>
#include <vector>

#include "plant.hpp"
#include "scenario.hpp"
#include "softjoint/joint/joint_controller.hpp"
#include "softjoint/protocol/messages.hpp"

namespace softjoint::closed_loop {

// What the loop talks to. In process: a JointController (InProcessController). A bus version may put its own
// transport behind the same calls.
class ControllerEndpoint {
 public:
  virtual ~ControllerEndpoint() = default;
  virtual joint::CommandStatus command(const OperatorEvent& event, uint64_t now_us) = 0;
  virtual void operator_alive(uint64_t now_us) = 0;
  virtual joint::TickOutputs tick(const joint::TickInputs& inputs) = 0;
  virtual joint::ControllerStatus status() const = 0;
};

// An operator event as the message an operator sends for it to node (values as they are: the bus rounds them
// when it encodes the frame, sim_host/nodes/operator_frames.hpp).
protocol::Message operator_message(const OperatorEvent& event, uint8_t node = 1);

// Hands an operator event to a controller as its message, through joint::apply_operator_command: the mapping
// JointNode applies to the bus's frames, so in process and on the bus a command does the same.
joint::CommandStatus apply_operator_event(joint::JointController* controller, const OperatorEvent& event,
                                          uint64_t now_us);
// The operator's heartbeat, the same way.
void apply_operator_alive(joint::JointController* controller, uint64_t now_us);

class InProcessController : public ControllerEndpoint {
 public:
  explicit InProcessController(joint::JointController* controller) : controller_(controller) {}
  joint::CommandStatus command(const OperatorEvent& event, uint64_t now_us) override {
    return apply_operator_event(controller_, event, now_us);
  }
  void operator_alive(uint64_t now_us) override { apply_operator_alive(controller_, now_us); }
  joint::TickOutputs tick(const joint::TickInputs& inputs) override { return controller_->tick(inputs); }
  joint::ControllerStatus status() const override { return controller_->status(); }

 private:
  joint::JointController* controller_;
};

struct LogRow {
  double t_s = 0.0;
  double theta_goal_rad = 0.0;            // as the controller holds it (accepted setpoints only)
  double stiffness_pressure_kPa = 0.0;    // P_S as the controller holds it
  double theta_rad = 0.0;                 // plant truth
  double thetadot_rad_per_s = 0.0;        // plant truth
  double theta_estimate_rad = 0.0;        // the controller's Kalman filter
  double thetadot_estimate_rad_per_s = 0.0;
  double gyro_bias_estimate_rad_per_s = 0.0;
  double gyro_measured_rad_per_s = 0.0;   // what the controller was handed this tick
  double pressure_kPa[2] = {0.0, 0.0};    // plant truth, gauge
  double desired_pressure_kPa[2] = {0.0, 0.0};
  double valve_command[2] = {0.0, 0.0};
  double external_torque_Nm = 0.0;        // plant truth (set value + pulses)
  int state = 0;                          // joint::JointState
  int mode = 0;                           // joint::ControlMode
  int faults = 0;                         // latched FaultBit set
  int mpc_iterations = 0;                 // of the last solve
  int mpc_ran = 0;                        // a solve happened in this tick
};

struct Refusal {
  uint64_t at_us = 0;
  OperatorAction action = OperatorAction::kArm;
  joint::CommandStatus status = joint::CommandStatus::kAccepted;
};

struct RunLog {
  std::string scenario;
  uint64_t seed = 0;
  std::vector<LogRow> rows;
  std::vector<Refusal> refusals;
};

// Loads the plant parameter file, applies the scenario's overrides, validates. False with a reason.
bool make_plant_params(const Scenario& scenario, const std::string& plant_file, sim::PlantParams* out,
                       std::string* error);

// Runs the scenario to its end. False (with a reason, *log partly filled) only for an invalid scenario or a
// fault the plant refused; the controller's refusals and faults are data in the log.
bool run_lockstep(const Scenario& scenario, const sim::PlantParams& plant_params, ControllerEndpoint* endpoint,
                  RunLog* log, std::string* error);

// Writes the log as CSV with a header, every `decimation`-th row (>= 1). False if the file cannot be written.
bool write_log_csv(const RunLog& log, const std::string& path, int decimation, std::string* error);

// The CSV column names, in order.
const std::vector<std::string>& log_columns();

// Bit-for-bit equality of two logs (rows and refusals), for determinism checks.
bool logs_identical(const RunLog& a, const RunLog& b);

}  // namespace softjoint::closed_loop
