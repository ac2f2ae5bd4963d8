#pragma once
// Everything the joint controller is configured with, in internal units. One struct so that a parameter file,
// the bus and the firmware's flash record all fill the same thing, through the one parameter table
// (parameter_table.hpp), which also holds every default.

#include "softjoint/control/baseline/two_state_mpc.hpp"
#include "softjoint/control/mpc/mpc_types.hpp"
#include "softjoint/control/pid.hpp"
#include "softjoint/control/stiffness_targets.hpp"
#include "softjoint/estimation/joint_filter.hpp"
#include "softjoint/joint/safety_supervisor.hpp"
#include "softjoint/model/joint_model.hpp"

namespace softjoint::joint {

inline constexpr int kMpcHorizon = 20;
// The longest sensor latency the MPC's start state is predicted over (ControllerConfig::sensor_latency_ticks).
inline constexpr int kMaxLatencyTicks = 20;

// Which joint model drives the Kalman filter's prediction of thetaddot.
enum class FilterModel : uint8_t {
  kConstantVelocity = 0,  // no model: thetaddot is process noise alone
  kPaperTorque = 1,       // Eq. 7: K_s (alpha_2 (P_D0 - P_0) + alpha_3 (P_D1 - P_1)) / I - K_d thetadot / I
  kEquilibriumPlane = 2,  // Eqs. 1, 3, 5: (K_s (alpha_1 + alpha_2 P_0 + alpha_3 P_1 - theta) - K_d thetadot) / I
};

struct ControllerConfig {
  model::JointParams joint;                         // the identified linear model (never the plant's values)
  float inner_period_s = 0.001f;                    // the 1 kHz tick: filter, supervisor, PID loops
  int mpc_period_ticks = 3;                         // MPC every 3 ticks: 333 Hz, above the paper's 300 Hz
  // How old the samples are when they reach the controller (transport and sensor delay), in inner ticks. The MPC
  // starts from the filter's estimate predicted this far ahead with the desired pressures applied since (the
  // estimate describes the joint when the samples were taken). 0: no prediction; at most kMaxLatencyTicks
  // (20 ms at 1 kHz: the Monte Carlo's worst transport latency).
  int sensor_latency_ticks = 0;
  model::Discretization discretization = model::Discretization::kTustin;
  // The MPC's prediction model. The equilibrium plane holds the joint where the paper's Eq. 7 limit-cycles
  // against a spring-like joint (tests/unit/joint); kPaper stays available for comparison.
  model::ModelStructure mpc_model = model::ModelStructure::kEquilibriumPlane;
  control::mpc::MpcWeights mpc_weights;
  control::mpc::MpcLimits mpc_limits;
  control::mpc::MpcSettings mpc_settings;
  // The 2-state baseline (ControlMode::kBaselineMpc), run at the same rate for the comparison of Table I.
  control::baseline::TwoStateWeights baseline_weights;
  control::baseline::TwoStateLimits baseline_limits;
  control::baseline::TwoStateSettings baseline_settings;
  control::PidParams<float> pid;                    // the same gains for both bladders
  estimation::JointFilterParams<float> filter;      // the model coupling is filled in by configure()
  FilterModel filter_model = FilterModel::kEquilibriumPlane;
  // Offset-free control: the MPC removes the filter's disturbance estimate d (joint_filter.hpp). Needs the
  // equilibrium-plane structure for both the filter and the MPC; off, d is still estimated but not used.
  bool offset_free = true;
  // The MPC's pressure model with b = a (unity DC gain), as the PID loops' integral action makes it; false uses
  // the identified b (the paper's Eq. 4 as fitted).
  bool unity_pressure_gain = true;
  control::StiffnessLimits stiffness_limits;
  control::StiffnessCurve stiffness_curve;          // K(P_S) for stiffness commands in N m/rad (tools/sysid)
  bool explicit_stiffness_slope = false;            // false: M from the model's plane (stiffness_targets.hpp)
  double stiffness_slope_kPa_per_rad = 0.0;         // M when explicit
  SupervisorParams supervisor;

  // Every field that parameter_table.cpp lists gets the table's default: ControllerConfig{} is the configuration
  // that ships (the identified model and the tuned values; sim_host/params/controller_tuned.ini says how they
  // were found). Fields outside the table (the baseline's) keep their structs' defaults.
  ControllerConfig();
};

enum class ConfigError : uint8_t {
  kOk = 0,
  kJointModel,      // model::validate() refused the joint parameters
  kTiming,          // inner period outside (0, 5 ms], MPC period outside 1..20 ticks or latency outside 0..20
  kDiscretization,  // the model could not be discretized at the MPC step
  kMpc,             // the MPC refused weights, limits or settings
  kBaselineMpc,     // the 2-state baseline refused its weights, limits or settings
  kPid,
  kFilter,
  kStiffness,
  kSupervisor,
  kLimits,          // a limit beyond what the firmware allows (firmware_limits.hpp)
  kArmed,           // configuration changes only while disarmed
};

const char* to_string(ConfigError error);

}  // namespace softjoint::joint
