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
//
// Two ways to run it:
//   - tick(): everything in one call, the MPC solve inline in step 3 (the host nodes and the simulator).
//   - tick_inner() + solve_mpc_step(): the firmware's split. tick_inner() is the 1 kHz high-priority part; when an
//     MPC step is due it fills an MpcRequest (a copy of everything the solve needs) instead of solving. The
//     low-priority context runs solve_mpc_step() on that copy -- it touches only the two solvers, never the rest
//     of the controller -- and hands the MpcResult to a later tick_inner(), which applies it (one or more ticks
//     late: the latency of a real board). Results of a mode that was left meanwhile are dropped (epoch).
//   tick(in) is exactly tick_inner() with solve_mpc_step() called in the middle and its result applied at once.
//   The caller must not call configure() while a request is being solved (JointNode's parameter path may call
//   it: the firmware application holds parameter frames back while the MPC is busy).
//
// Time. Inside the controller time only goes forward: a tick whose time is not after the previous accepted
// tick's (a clock step back, or the same time twice) or more than filter.gates.max_step_s after it (a jump: the
// filter would refuse that step, and the PID would integrate over it) is refused -- nothing is integrated, the
// last valve commands are repeated (the safe ones if the valves are in their safe state) -- and counted
// (ControllerStatus::refused_ticks). After a jump time goes on from the refused tick. kFaultClock latches when it
// persists: two ticks refused for stepping back among three, or ten jumps in a row (one jump is a late tick of
// a stalled loop, as an emulated board has often); the controller then takes the clock as it is, and the fault
// resets once ticks have been accepted again. tick_clock.hpp judges each tick's time once: the filter, the plant
// monitor and the pressure loops of a tick integrate over the same dt.
//
// Limits. configure() re-validates every stored setpoint against the new limits: one that no longer holds is
// replaced by the neutral value of its range (P_S by its minimum, the direct pressures by P_min, the goal by
// the angle of the range nearest 0), and the pressures a fault holds are limited to the new range. No limit
// change leaves a value behind that the same command, sent now, would be refused.

#include <cstdint>

#include "softjoint/control/mpc/mpc_solver.hpp"
#include "softjoint/estimation/model_coupling.hpp"
#include "softjoint/joint/controller_config.hpp"
#include "softjoint/joint/joint_state_machine.hpp"
#include "softjoint/joint/tick_clock.hpp"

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
  bool mpc_ran = false;                     // an MPC result was applied in this tick (solved inline or arrived)
  bool mpc_requested = false;               // tick_inner(): *request was filled, an MPC step should start now
};

// Everything one MPC step needs, copied out of the controller by tick_inner() (so the solve can run in another
// context while the inner ticks go on).
struct MpcRequest {
  uint32_t sequence = 0;  // counts requests; the result carries it back
  uint32_t epoch = 0;     // the mode run it belongs to; a result of an older epoch is dropped
  ControlMode mode = ControlMode::kPositionStiffnessMpc;  // kPositionStiffnessMpc or kBaselineMpc
  bool reset_mpc_warm_start = false;       // the controller left or (re)entered a mode since the last solve
  bool reset_baseline_warm_start = false;
  float theta_rad = 0.0f;                  // filter estimate at the request
  float thetadot_rad_per_s = 0.0f;
  float pressure_kPa[2] = {0.0f, 0.0f};
  float previous_desired_kPa[2] = {0.0f, 0.0f};  // the P_D applied now (the MPC's u_{-1})
  float theta_goal_rad = 0.0f;
  float stiffness_pressure_kPa = 0.0f;
  float disturbance_rad = 0.0f;            // the equilibrium-angle offset d the MPC removes (0: offset-free off)
  float baseline_input_rad = 0.0f;         // the baseline's last theta_e
  // The desired pressures of the last latency_ticks inner ticks, oldest first: what acted on the joint since
  // the samples behind the estimate were taken (ControllerConfig::sensor_latency_ticks).
  int latency_ticks = 0;
  float applied_kPa[kMaxLatencyTicks][2] = {};
};

struct MpcResult {
  uint32_t sequence = 0;
  uint32_t epoch = 0;
  ControlMode mode = ControlMode::kPositionStiffnessMpc;
  control::mpc::SolveStatus status = control::mpc::SolveStatus::kNotConfigured;
  int iterations = 0;
  bool usable = false;                     // desired_kPa holds a solution (solved, or the iteration cap)
  bool budget_exhausted = false;           // the solve ran out of its work budget (the plan is the best feasible)
  float desired_kPa[2] = {0.0f, 0.0f};
  float baseline_input_rad = 0.0f;         // kBaselineMpc: the new theta_e
};

// What the heartbeat and the telemetry report: assembled by JointController::status() from the sensor state,
// the filter, the mode runner, the state machine and the tick clock whenever it is asked for. The controller
// itself never reads it back.
struct ControllerStatus {
  JointState state = JointState::kBoot;
  ControlMode mode = ControlMode::kVent;
  uint16_t latched_faults = 0;
  float theta_rad = 0.0f;
  float thetadot_rad_per_s = 0.0f;
  float gyro_bias_rad_per_s = 0.0f;
  float disturbance_rad = 0.0f;  // the filter's equilibrium-angle offset d (joint_filter.hpp)
  float pressure_kPa[2] = {0.0f, 0.0f};
  float desired_pressure_kPa[2] = {0.0f, 0.0f};
  float theta_goal_rad = 0.0f;
  float stiffness_pressure_kPa = 0.0f;
  control::mpc::SolveStatus mpc_status = control::mpc::SolveStatus::kNotConfigured;
  int mpc_iterations = 0;
  uint32_t mpc_solves = 0;
  uint32_t refused_ticks = 0;  // ticks refused for their time (see "Time" above)
  uint32_t mpc_budget_exhausted = 0;       // solves that ran out of their work budget (MpcSettings::work_budget)
};

class JointController {
 public:
  // float32 throughout: the same solver on the host and the Cortex-M4F (about 15 KB; double would be emulated there).
  using Mpc = control::mpc::MpcSolver<float, kMpcHorizon, float>;

  // Validates and applies a configuration; refused (nothing changed) while armed or if anything is invalid.
  // The first successful call finishes the boot.
  ConfigError configure(const ControllerConfig& config);
  // A refused boot (configure() never succeeded) latches kFaultInvalidParameters.
  void fail_boot() { state_machine_.finish_boot(false); }

  // Operator commands. Every accepted command counts as a sign of life for the command timeout.
  // Arming (from idle) starts from a hold: the goal becomes the current angle, P_S the current mean bladder
  // pressure and the direct pressures the current ones (each within its limits), so a reference sent before
  // arming, or before a fault, is never executed unless it is sent again.
  CommandStatus arm(uint64_t now_us);
  CommandStatus disarm(uint64_t now_us);
  CommandStatus set_mode(uint8_t mode, uint64_t now_us);
  // theta_goal within the MPC's angle limits, P_S within the stiffness range; refused otherwise.
  CommandStatus set_setpoint(float theta_goal_rad, float stiffness_pressure_kPa, uint64_t now_us);
  // The same with the stiffness in N m/rad, mapped to P_S through the identified K(P_S) curve; refused if there
  // is no curve or the stiffness is outside what the P_S range reaches.
  CommandStatus set_setpoint_stiffness(float theta_goal_rad, float stiffness_Nm_per_rad, uint64_t now_us);
  // For kDirectPressure: both within [P_min, P_max]; refused otherwise.
  CommandStatus set_direct_pressures(float p_d0_kPa, float p_d1_kPa, uint64_t now_us);
  void emergency_stop();
  CommandStatus reset_faults(uint64_t now_us);
  // An operator heartbeat: no command, only proof that the operator is there.
  void operator_alive(uint64_t now_us) { last_command_us_ = now_us; }

  // One inner tick with the MPC solved inline (see the top of this file).
  TickOutputs tick(const TickInputs& inputs);
  // The split: `arrived` is the result of the last request if its solve finished since the previous call
  // (nullptr if not); out.mpc_requested says *request was filled and a solve should start.
  TickOutputs tick_inner(const TickInputs& inputs, const MpcResult* arrived, MpcRequest* request);
  // The MPC step of a request: uses the solvers and the configuration only. Safe to run while tick_inner()
  // runs (in a lower-priority context), as long as configure() is not called meanwhile.
  MpcResult solve_mpc_step(const MpcRequest& request);

  ControllerStatus status() const;
  const ControllerConfig& config() const { return config_; }
  const JointStateMachine& state_machine() const { return state_machine_; }
  const Mpc& mpc() const { return mpc_; }

 private:
  // The last samples and when they came (the supervisor's ages, the pressure loops' measurement).
  struct SensorState {
    uint64_t last_pressure_us = 0;
    uint64_t last_imu_us = 0;
    bool pressure_received = false;
    bool imu_received = false;
    float pressure_kPa[2] = {0.0f, 0.0f};
    estimation::ImuSample imu;
  };
  // The filter's estimate as the rest of the tick uses it (zero until the first IMU sample initialized it).
  struct Estimate {
    float theta_rad = 0.0f;
    float thetadot_rad_per_s = 0.0f;
    float gyro_bias_rad_per_s = 0.0f;
    float disturbance_rad = 0.0f;
  };
  // What the operator asked for (validated when accepted, again on every configure()).
  struct References {
    float theta_goal_rad = 0.0f;
    float stiffness_pressure_kPa = 0.0f;
    float direct_pressure_kPa[2] = {0.0f, 0.0f};
  };
  // The mode runner: which mode runs since when, the desired pressures it sets, and the MPC's bookkeeping.
  // Warm-start resets are carried to the solver by the next request, so the inner tick never touches a solver
  // that may be in use.
  struct ModeRunner {
    bool running = false;  // a mode ran in the previous tick (to detect entry)
    ControlMode mode = ControlMode::kVent;
    // Desired pressures: what the PID loops track; safe_desired_kPa is the last P_D from a healthy mode.
    float desired_kPa[2] = {0.0f, 0.0f};
    float safe_desired_kPa[2] = {0.0f, 0.0f};
    float baseline_input_rad = 0.0f;  // theta_e applied last by the baseline
    uint32_t ticks_since_mpc = 0;
    uint32_t sequence = 0;
    uint32_t epoch = 0;
    bool reset_mpc_pending = false;
    bool reset_baseline_pending = false;
    bool solver_failed = false;  // a solve returned nothing usable: kFaultMpcTrouble until reset_faults()
    // What the last applied solve said, and the counts since boot.
    control::mpc::SolveStatus last_status = control::mpc::SolveStatus::kNotConfigured;
    int last_iterations = 0;
    uint32_t solves = 0;
    uint32_t budget_exhausted = 0;
  };

  Estimate estimate() const;
  void update_filter(const TickInputs& in, float dt_s);
  void update_monitor(const TickInputs& in, float dt_s);
  void enter_safe_state();
  void hold_where_it_is();
  // inline_solve: tick() solves a due request at once; tick_inner() hands it out through *request.
  void choose_desired_pressures(const MpcResult* arrived, MpcRequest* request, bool inline_solve, TickOutputs* out);
  TickOutputs run_tick(const TickInputs& in, const MpcResult* arrived, MpcRequest* request, bool inline_solve);
  TickOutputs refuse_tick(const TickTime& time);
  void revalidate_setpoints(const ControllerConfig& c);
  void make_mpc_request(MpcRequest* request);
  void apply_mpc_result(const MpcResult& result);
  MpcResult solve_position_stiffness(const MpcRequest& request);
  MpcResult solve_baseline(const MpcRequest& request);
  void on_mode_entry();
  uint16_t still_active_faults() const;
  float pressure_loop(int i, float dt_s);  // the valve command of bladder i (no filling at the pressure limit)

  // A range of doubles as the floats inside it: for a float x, contains(x) exactly when x is finite and
  // lo <= double(x) <= hi. The operator's commands are judged so, in float (the bus's type), without the M4F's
  // emulated double conversions and compares (about 230 instructions a setpoint).
  struct FloatRange {
    float lo = 0.0f;  // the smallest float at or above the double lower limit
    float hi = 0.0f;  // the largest float at or below the double upper limit
    bool contains(float x) const { return x >= lo && x <= hi; }
  };
  static FloatRange float_range(double lo, double hi);
  // The ranges a command and a stored setpoint must lie in, from one configuration (set_setpoint,
  // set_direct_pressures, revalidate_setpoints).
  struct CommandRanges {
    FloatRange theta_goal, stiffness_pressure, direct_pressure;
    static CommandRanges from(const ControllerConfig& c);
  };

  // Configuration and what configure() derived from it.
  ControllerConfig config_;
  bool configured_ = false;
  CommandRanges ranges_ = CommandRanges::from(config_);  // config_'s, also before the first configure()
  control::StiffnessTargetParams<float> stiffness_;
  estimation::JointFilterParams<float> filter_params_;
  estimation::ModelAccelRow<float> accel_row_;
  float accel_offset_rad_per_s2_ = 0.0f;  // the state-independent constant of the filter's model (alpha_1)
  float mpc_theta_offset_rad_ = 0.0f;  // the MPC's angle state is theta minus this (and minus d when offset-free)
  bool uses_disturbance_ = false;      // offset-free: the MPC takes the filter's d
  float fill_below_kPa_ = 0.0f;        // a bladder below this may be filled: float(x) < it iff double(x) < P_max
  float vent_per_kPa_ = 0.0f;          // above it: 1 / (over-pressure trip - P_max), 0 if there is no margin

  // The parts that run.
  JointStateMachine state_machine_;
  TickClock clock_{config_.filter.gates.max_step_s};  // config_ comes first: no second ControllerConfig built
  SensorState sensors_;
  estimation::JointFilterState<float> filter_;
  bool filter_initialized_ = false;
  PlantMonitorState monitor_;     // the plant-fault detectors' windows (plant_monitor.hpp)
  uint16_t monitor_faults_ = 0;   // the bits they hold active after the last accepted tick
  References refs_;
  ModeRunner runner_;
  Mpc mpc_;
  control::baseline::TwoStateMpc<float, kMpcHorizon> baseline_;
  control::PressurePid<float> pid_[2];
  uint64_t last_command_us_ = 0;
  TickOutputs last_outputs_;  // what a refused tick repeats; the monitor's commands in force
  // The desired pressures of the last kMaxLatencyTicks accepted ticks (a ring; applied_head_ is the next slot).
  float applied_kPa_[kMaxLatencyTicks][2] = {};
  int applied_head_ = 0;
  // The MPC's model over one inner tick, in the MPC's coordinates: the latency prediction's step.
  model::StateMatrix<float> inner_Ad_ = model::StateMatrix<float>::Zero();
  model::InputMatrix<float> inner_Bd_ = model::InputMatrix<float>::Zero();
};

}  // namespace softjoint::joint
