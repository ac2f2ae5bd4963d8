#pragma once
// The joint controller: filter, supervisor, state machine, MPC and the two pressure loops in one fixed-memory
// object. The same class runs in the firmware and in the Linux controller node; the in-process simulator drives
// it directly. It reads no clock: every call carries the time of the tick in microseconds.
//
// One inner tick (1 kHz):
//   1. the samples that arrived this tick update the Kalman filter (or it only predicts),
//   2. the supervisor judges ages and values and the state machine latches what it reports,
//   3. the safe action or the mode decides the desired pressures P_D (the MPC runs every mpc_period_ticks),
//   4. the PID loops turn P_D into valve commands.
// A fault seen in step 2 reaches the valves in step 4 of the same tick.

#include <cstdint>

#include "softjoint/control/mpc/mpc_solver.hpp"
#include "softjoint/estimation/model_coupling.hpp"
#include "softjoint/joint/controller_config.hpp"
#include "softjoint/joint/joint_state_machine.hpp"

namespace softjoint::joint {

struct TickInputs {
  uint64_t now_us = 0;
  bool pressure_fresh = false;  // a pressure sample arrived since the last tick
  float pressure_kPa[2] = {0.0f, 0.0f};
  bool imu_fresh = false;       // an IMU sample arrived since the last tick
  estimation::ImuSample imu;
};

struct TickOutputs {
  float valve_command[2] = {-1.0f, -1.0f};  // [-1, 1]: positive fills, negative vents
  float desired_pressure_kPa[2] = {0.0f, 0.0f};
  bool mpc_ran = false;                     // an MPC solve happened in this tick
};

// What the heartbeat and the telemetry report.
struct ControllerStatus {
  JointState state = JointState::kBoot;
  ControlMode mode = ControlMode::kVent;
  uint16_t latched_faults = 0;
  float theta_rad = 0.0f;
  float thetadot_rad_per_s = 0.0f;
  float gyro_bias_rad_per_s = 0.0f;
  float pressure_kPa[2] = {0.0f, 0.0f};
  float desired_pressure_kPa[2] = {0.0f, 0.0f};
  float theta_goal_rad = 0.0f;
  float stiffness_pressure_kPa = 0.0f;
  control::mpc::SolveStatus mpc_status = control::mpc::SolveStatus::kNotConfigured;
  int mpc_iterations = 0;
  uint32_t mpc_solves = 0;
};

class JointController {
 public:
  using Mpc = control::mpc::MpcSolver<float, kMpcHorizon>;

  // Validates and applies a configuration; refused (nothing changed) while armed or if anything is invalid.
  // The first successful call finishes the boot.
  ConfigError configure(const ControllerConfig& config);
  // A refused boot (configure() never succeeded) latches kFaultInvalidParameters.
  void fail_boot() { state_machine_.finish_boot(false); }

  // Operator commands. Every accepted command counts as a sign of life for the command timeout.
  CommandStatus arm(uint64_t now_us);
  CommandStatus disarm(uint64_t now_us);
  CommandStatus set_mode(uint8_t mode, uint64_t now_us);
  // theta_goal within the MPC's angle limits, P_S within the stiffness range; refused otherwise.
  CommandStatus set_setpoint(float theta_goal_rad, float stiffness_pressure_kPa, uint64_t now_us);
  // For kDirectPressure: both within [P_min, P_max]; refused otherwise.
  CommandStatus set_direct_pressures(float p_d0_kPa, float p_d1_kPa, uint64_t now_us);
  void emergency_stop();
  CommandStatus reset_faults(uint64_t now_us);
  // An operator heartbeat: no command, only proof that the operator is there.
  void operator_alive(uint64_t now_us) { last_command_us_ = now_us; }

  TickOutputs tick(const TickInputs& inputs);

  const ControllerStatus& status() const { return status_; }
  const ControllerConfig& config() const { return config_; }
  const JointStateMachine& state_machine() const { return state_machine_; }
  const Mpc& mpc() const { return mpc_; }

 private:
  void update_filter(const TickInputs& in);
  void enter_safe_state();
  void choose_desired_pressures(bool* mpc_ran);
  void run_mpc();
  void run_baseline();
  void on_mode_entry();
  uint16_t still_active_faults() const;

  ControllerConfig config_;
  bool configured_ = false;
  JointStateMachine state_machine_;
  Mpc mpc_;
  control::baseline::TwoStateMpc<float, kMpcHorizon> baseline_;
  float baseline_input_rad_ = 0.0f;  // theta_e applied last by the baseline
  control::StiffnessTargetParams<float> stiffness_;
  estimation::JointFilterParams<float> filter_params_;
  estimation::ModelAccelRow<float> accel_row_;
  float accel_offset_rad_per_s2_ = 0.0f;
  float mpc_theta_offset_rad_ = 0.0f;  // the MPC's angle state is theta minus this  // the state-independent constant of the filter's model
  estimation::JointFilterState<float> filter_;
  bool filter_initialized_ = false;
  control::PressurePid<float> pid_[2];

  // Timing, on the caller's clock.
  uint64_t now_us_ = 0;
  uint64_t last_tick_us_ = 0;
  bool has_ticked_ = false;
  uint64_t last_command_us_ = 0;
  uint64_t last_pressure_us_ = 0;
  uint64_t last_imu_us_ = 0;
  bool pressure_received_ = false;
  bool imu_received_ = false;
  estimation::ImuSample last_imu_;
  uint32_t ticks_since_mpc_ = 0;

  // Operator references.
  float theta_goal_rad_ = 0.0f;
  float stiffness_pressure_kPa_ = 0.0f;
  float direct_pressure_kPa_[2] = {0.0f, 0.0f};
  // Desired pressures: what the PID loops track; safe_desired_ is the last P_D that came from a healthy mode.
  float desired_[2] = {0.0f, 0.0f};
  float safe_desired_[2] = {0.0f, 0.0f};
  bool mpc_trouble_ = false;
  ControlMode running_mode_ = ControlMode::kVent;
  bool running_ = false;  // a mode ran in the previous tick (to detect entry)

  ControllerStatus status_;
};

}  // namespace softjoint::joint
