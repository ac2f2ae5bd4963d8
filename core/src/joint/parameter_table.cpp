#include "softjoint/joint/parameter_table.hpp"

#include <cmath>
#include <cstddef>
#include <cstring>
#include <type_traits>
#include <utility>

#include "softjoint/joint/firmware_limits.hpp"
#include "softjoint/protocol/protocol_constants.hpp"

namespace softjoint::joint {
namespace {

using L = FirmwareLimits;
constexpr unsigned kR = 2u;   // required in a parameter file (the identified model is never defaulted silently)
constexpr unsigned kRO = 4u;  // read-only

// THE TABLE. P(name, bus id, ControllerConfig field, unit, min, max, default, flags) fills a ControllerConfig field;
// N(name, bus id, type, unit, min, max, default, flags) is the node's own (JointNodeSettings). Bus ids are stable:
// append new parameters with new ids. The defaults are the configuration that ships: the identified model of
// sim_host/params/controller_identified.ini (tools/sysid) and the tuning that sim_host/params/controller_tuned.ini
// records the reasons for.
#define SOFTJOINT_PARAMETERS(P, N)                                                                                   \
  N("node_id", param_id::kNodeId, kUint32, "", protocol::kNodeMin, protocol::kNodeMax, 1, 0)                        \
  N("telemetry_rate_hz", param_id::kTelemetryRateHz, kUint32, "Hz", 0, 500, 100, 0)                                 \
  P("supervisor.command_timeout_s", 3, supervisor.command_timeout_s, "s", 0.05, L::kMaxCommandTimeout_s, 0.5, 0)    \
  P("mpc_weight.angle_per_rad2", 10, mpc_weights.angle_per_rad2, "1/rad^2", 0, 1e6, 5.0e3, 0)                      \
  P("mpc_weight.velocity_per_rad2_s2", 11, mpc_weights.velocity_per_rad2_s2, "s^2/rad^2", 0, 1e6, 1.0, 0)          \
  P("mpc_weight.pressure_per_kPa2", 12, mpc_weights.pressure_per_kPa2, "1/kPa^2", 0, 1e6, 0.05, 0)                 \
  P("mpc_limit.pressure_step_max_kPa", 13, mpc_limits.pressure_step_max_kPa, "kPa", 0, 50, 4.0, 0)                 \
  P("mpc_limit.theta_min_rad", 20, mpc_limits.theta_min_rad, "rad", -L::kMaxAbsAngle_rad, 0, -1.309, 0)            \
  P("mpc_limit.theta_max_rad", 21, mpc_limits.theta_max_rad, "rad", 0, L::kMaxAbsAngle_rad, 1.309, 0)              \
  P("mpc_limit.pressure_min_kPa", param_id::kPressureMinKPa, mpc_limits.pressure_min_kPa, "kPa", 0, 50, 0.0, 0)     \
  P("mpc_limit.pressure_max_kPa", param_id::kPressureMaxKPa, mpc_limits.pressure_max_kPa,                            \
    "kPa", 10, L::kMaxPressure_kPa, 137.9, 0)                                                                       \
  P("pid.kp_per_kPa", 30, pid.kp_per_kPa, "1/kPa", 0, 10, 0.05, 0)                                                 \
  P("pid.ki_per_kPa_s", 31, pid.ki_per_kPa_s, "1/(kPa s)", 0, 100, 0.5, 0)                                         \
  P("pid.kd_s_per_kPa", 32, pid.kd_s_per_kPa, "s/kPa", 0, 1, 0.001, 0)                                               \
  P("stiffness.slope_kPa_per_rad", 40, stiffness_slope_kPa_per_rad, "kPa/rad", -500, 0, 0.0, 0)                    \
  N("firmware_build", param_id::kFirmwareBuild, kUint32, "", 0, 16777215, 0, kRO)                                    \
  P("stiffness.explicit_slope", 60, explicit_stiffness_slope, "", 0, 1, false, 0)                                  \
  /* The identified joint model (tools/sysid writes exactly these keys). */                                         \
  P("inertia_kg_m2", 100, joint.inertia_kg_m2, "kg m^2", 1e-4, 10, 0.0743891156, kR)                                \
  P("damping_Nm_s_per_rad", 101, joint.damping_Nm_s_per_rad, "N m s/rad", 0, 1e3, 2.80295389, kR)                   \
  P("stiffness_Nm_per_rad", 102, joint.stiffness_Nm_per_rad, "N m/rad", 0, 1e4, 33.6142178, kR)                     \
  P("alpha1_rad", 103, joint.alpha1_rad, "rad", -3.2, 3.2, 0.0587956718, kR)                                        \
  P("alpha2_rad_per_kPa", 104, joint.alpha2_rad_per_kPa, "rad/kPa", -1, 1, 0.00895468214, kR)                       \
  P("alpha3_rad_per_kPa", 105, joint.alpha3_rad_per_kPa, "rad/kPa", -1, 1, -0.00856224726, kR)                      \
  P("pressure_pole_per_s", 106, joint.pressure_pole_per_s, "1/s", 0, 1e4, 13.4954422, kR)                           \
  P("pressure_gain_per_s", 107, joint.pressure_gain_per_s, "1/s", 0, 1e4, 13.5428428, kR)                           \
  /* Timing and model structure. */                                                                                 \
  P("inner_period_s", 110, inner_period_s, "s", 1e-4, 0.005, 0.001, 0)                                              \
  P("mpc_period_ticks", 111, mpc_period_ticks, "ticks", 1, 20, 3, 0)                                                \
  P("sensor_latency_ticks", 117, sensor_latency_ticks, "ticks", 0, kMaxLatencyTicks, 8, 0)                          \
  P("mpc_model", 112, mpc_model, "", 0, 1, model::ModelStructure::kEquilibriumPlane, 0)                             \
  P("discretization", 113, discretization, "", 0, 1, model::Discretization::kTustin, 0)                             \
  P("filter_model", 114, filter_model, "", 0, 2, FilterModel::kEquilibriumPlane, 0)                                 \
  P("offset_free", 115, offset_free, "", 0, 1, true, 0)                                                             \
  P("unity_pressure_gain", 116, unity_pressure_gain, "", 0, 1, true, 0)                                             \
  /* MPC cost (mpc_types.hpp), limits and solver settings. */                                                       \
  P("mpc_weight.input_rate_per_kPa2", 120, mpc_weights.input_rate_per_kPa2, "1/kPa^2", 0, 1e6, 2.5, 0)              \
  P("mpc_weight.terminal_angle_per_rad2", 121, mpc_weights.terminal_angle_per_rad2, "1/rad^2", 0, 1e8, 0.0, 0)      \
  P("mpc_weight.terminal_velocity_per_rad2_s2", 122, mpc_weights.terminal_velocity_per_rad2_s2, "s^2/rad^2", 0, 1e8, \
    0.0, 0)                                                                                                          \
  P("mpc_weight.terminal_pressure_per_kPa2", 123, mpc_weights.terminal_pressure_per_kPa2, "1/kPa^2", 0, 1e8, 0.0, 0) \
  P("mpc_weight.angle_violation_per_rad", 124, mpc_weights.angle_violation_per_rad, "1/rad", 0, 1e9, 1.0e5, 0)      \
  P("mpc.max_iterations", 125, mpc_settings.max_iterations, "", 1, 1000, 25, 0)                                     \
  P("mpc.work_budget", 126, mpc_settings.work_budget, "work units", 0, 1e7, 280000, 0)                              \
  P("mpc.tolerance", 127, mpc_settings.tolerance, "", 0, 1, 0.0, 0)                                                 \
  P("mpc.dependent_pivot", 128, mpc_settings.dependent_pivot, "", 0, 1, 0.0, 0)                                     \
  P("mpc.warm_start", 129, mpc_settings.warm_start, "", 0, 1, true, 0)                                              \
  /* Pressure PID (both bladders). */                                                                               \
  P("pid.derivative_filter_s", 130, pid.derivative_filter_s, "s", 0, 1, 0.005, 0)                                   \
  P("pid.output_min", 131, pid.output_min, "", -1, 0, -1, 0)                                                        \
  P("pid.output_max", 132, pid.output_max, "", 0, 1, 1, 0)                                                          \
  /* Kalman filter (joint_filter.hpp, filter_common.hpp); the model row is filled in by configure(). */             \
  P("filter.gyro_noise_rad_per_s_per_sqrt_Hz", 140, filter.noise.gyro_noise_rad_per_s_per_sqrt_Hz, "rad/s/sqrt(Hz)", \
    0, 1, 0.0001745, 0)                                                                                              \
  P("filter.gyro_bias_walk_rad_per_s_per_sqrt_s", 141, filter.noise.gyro_bias_walk_rad_per_s_per_sqrt_s,            \
    "rad/s/sqrt(s)", 0, 1, 0.0001, 0)                                                                                \
  P("filter.accel_noise_m_per_s2_per_sqrt_Hz", 142, filter.noise.accel_noise_m_per_s2_per_sqrt_Hz, "m/s^2/sqrt(Hz)", \
    0, 10, 0.00392, 0)                                                                                               \
  P("filter.gyro_limit_rad_per_s", 143, filter.gates.gyro_limit_rad_per_s, "rad/s", 0, L::kMaxGyro_rad_per_s, 20, 0) \
  P("filter.accel_norm_tolerance_m_per_s2", 144, filter.gates.accel_norm_tolerance_m_per_s2, "m/s^2", 0, 100, 1, 0) \
  P("filter.innovation_gate_chi2", 145, filter.gates.innovation_gate_chi2, "", 0, 1e9, 16, 0)                       \
  P("filter.max_step_s", 146, filter.gates.max_step_s, "s", 0, 1, 0.005, 0)                                         \
  P("filter.gravity_m_per_s2", 147, filter.gates.gravity_m_per_s2, "m/s^2", 9, 10.5, 9.80665, 0)                    \
  P("filter.accel_process_noise_rad_per_s2_per_sqrt_Hz", 148, filter.accel_process_noise_rad_per_s2_per_sqrt_Hz,    \
    "rad/s^2/sqrt(Hz)", 0, 1e6, 2, 0)                                                                                \
  P("filter.unmodelled_accel_rad_per_s2", 149, filter.unmodelled_accel_rad_per_s2, "rad/s^2", 0, 1e6, 1, 0)         \
  P("filter.unmodelled_accel_fraction", 150, filter.unmodelled_accel_fraction, "", 0, 10, 0.1, 0)                   \
  P("filter.centripetal_error_fraction", 151, filter.centripetal_error_fraction, "", 0, 10, 1, 0)                   \
  P("filter.accel_bias_learning_max_rate_rad_per_s", 152, filter.accel_bias_learning_max_rate_rad_per_s, "rad/s", 0, \
    100, 0.05, 0)                                                                                                    \
  P("filter.lever_arm_m", 153, filter.lever_arm_m, "m", 0, 10, 0.3, 0)                                              \
  P("filter.initial_theta_sigma_rad", 154, filter.initial_theta_sigma_rad, "rad", 0, 10, 0.5, 0)                    \
  P("filter.initial_thetadot_sigma_rad_per_s", 155, filter.initial_thetadot_sigma_rad_per_s, "rad/s", 0, 100, 1, 0) \
  P("filter.initial_bias_sigma_rad_per_s", 156, filter.initial_bias_sigma_rad_per_s, "rad/s", 0, 10, 0.02, 0)       \
  P("filter.disturbance_walk_rad_per_sqrt_s", 157, filter.disturbance_walk_rad_per_sqrt_s, "rad/sqrt(s)", 0, 100, 2, \
    0)                                                                                                               \
  P("filter.initial_disturbance_sigma_rad", 158, filter.initial_disturbance_sigma_rad, "rad", 0, 10, 0.1, 0)        \
  P("filter.unmodelled_accel_walk_rad_per_s2_per_sqrt_s", 159, filter.unmodelled_accel_walk_rad_per_s2_per_sqrt_s,  \
    "rad/s^2/sqrt(s)", 0, 1e6, 300, 0)                                                                               \
  P("filter.unmodelled_accel_time_constant_s", 160, filter.unmodelled_accel_time_constant_s, "s", 0, 100, 0.05, 0)  \
  P("filter.angle_walk_rad_per_sqrt_s", 161, filter.angle_walk_rad_per_sqrt_s, "rad/sqrt(s)", 0, 100, 0.03, 0)      \
  P("filter.gyro_innovation_gate_chi2", 162, filter.gyro_innovation_gate_chi2, "", 0, 1e9, 1.0e4, 0)                \
  P("filter.initial_accel_bias_sigma_m_per_s2", 163, filter.initial_accel_bias_sigma_m_per_s2, "m/s^2", 0, 100, 0.3, \
    0)                                                                                                               \
  P("filter.accel_bias_walk_m_per_s2_per_sqrt_s", 164, filter.accel_bias_walk_m_per_s2_per_sqrt_s, "m/s^2/sqrt(s)", \
    0, 100, 0.0001, 0)                                                                                               \
  /* Stiffness targets (stiffness_targets.hpp) and the K(P_S) curve (tools/sysid). */                               \
  P("stiffness.stiffness_pressure_min_kPa", 170, stiffness_limits.stiffness_pressure_min_kPa, "kPa", 0,             \
    L::kMaxPressure_kPa, 0.0, 0)                                                                                     \
  P("stiffness.stiffness_pressure_max_kPa", 171, stiffness_limits.stiffness_pressure_max_kPa, "kPa", 0,             \
    L::kMaxPressure_kPa, 137.9, 0)                                                                                   \
  P("stiffness.pressure_min_kPa", 172, stiffness_limits.pressure_min_kPa, "kPa", 0, L::kMaxPressure_kPa, 0.0, 0)    \
  P("stiffness.pressure_max_kPa", 173, stiffness_limits.pressure_max_kPa, "kPa", 0, L::kMaxPressure_kPa, 137.9, 0)  \
  P("stiffness_curve.k0_Nm_per_rad", 174, stiffness_curve.k0_Nm_per_rad, "N m/rad", -1e4, 1e4, 9.32700271, 0)       \
  P("stiffness_curve.k1_Nm_per_rad_per_kPa", 175, stiffness_curve.k1_Nm_per_rad_per_kPa, "N m/rad/kPa", -1e3, 1e3,  \
    0.261729365, 0)                                                                                                  \
  P("stiffness_curve.k2_Nm_per_rad_per_kPa2", 176, stiffness_curve.k2_Nm_per_rad_per_kPa2, "N m/rad/kPa^2", -10, 10, \
    0.00087091953, 0)                                                                                                \
  /* Supervisor and the plant monitor (plant_monitor.hpp): more sensitive, never blind (firmware_limits.hpp). */    \
  P("supervisor.max_sensor_age_s", 180, supervisor.max_sensor_age_s, "s", 0, L::kMaxSensorAge_s, 0.003, 0)          \
  P("supervisor.over_pressure_kPa", 181, supervisor.over_pressure_kPa, "kPa", 0, L::kOverPressure_kPa, 145, 0)      \
  P("monitor.response_command", 182, supervisor.monitor.response_command, "", 0, 1, 0.7, 0)                         \
  P("monitor.response_settle_s", 183, supervisor.monitor.response_settle_s, "s", 0, L::kMaxMonitorWindow_s, 0.03, 0) \
  P("monitor.response_window_s", 184, supervisor.monitor.response_window_s, "s", 0, L::kMaxMonitorWindow_s, 0.05, 0) \
  P("monitor.response_min_change_kPa", 185, supervisor.monitor.response_min_change_kPa, "kPa", 0,                   \
    L::kMaxResponseChange_kPa, 0.5, 0)                                                                               \
  P("monitor.response_vent_floor_kPa", 186, supervisor.monitor.response_vent_floor_kPa, "kPa", 0, L::kMaxPressure_kPa, \
    15, 0)                                                                                                           \
  P("monitor.max_still_rate_rad_per_s", 187, supervisor.monitor.max_still_rate_rad_per_s, "rad/s", 0,               \
    L::kMaxGyro_rad_per_s, 0.5, 0)                                                                                   \
  P("monitor.leak_window_s", 188, supervisor.monitor.leak_window_s, "s", 0, L::kMaxMonitorWindow_s, 0.2, 0)         \
  P("monitor.leak_command", 189, supervisor.monitor.leak_command, "", 0, L::kMaxLeakCommand, 0.12, 0)               \
  P("monitor.leak_max_change_kPa", 190, supervisor.monitor.leak_max_change_kPa, "kPa", 0, L::kMaxResponseChange_kPa, \
    1, 0)                                                                                                            \
  P("monitor.leak_still_rate_rad_per_s", 191, supervisor.monitor.leak_still_rate_rad_per_s, "rad/s", 0,             \
    L::kMaxGyro_rad_per_s, 0.1, 0)                                                                                   \
  P("monitor.frozen_samples", 192, supervisor.monitor.frozen_samples, "samples", 0, L::kMaxFrozenSamples, 20, 0)    \
  P("monitor.gyro_full_scale_rad_per_s", 193, supervisor.monitor.gyro_full_scale_rad_per_s, "rad/s", 0, 1e3, 8.7, 0) \
  P("monitor.accel_full_scale_m_per_s2", 194, supervisor.monitor.accel_full_scale_m_per_s2, "m/s^2", 0, 1e4, 39.2, \
    0)                                                                                                               \
  P("monitor.bias_window_s", 195, supervisor.monitor.bias_window_s, "s", 0, L::kMaxMonitorWindow_s, 0.5, 0)         \
  P("monitor.gyro_bias_max_rad_per_s", 196, supervisor.monitor.gyro_bias_max_rad_per_s, "rad/s", 0,                 \
    L::kMaxGyroBiasBound_rad_per_s, 0.25, 0)                                                                         \
  P("monitor.max_still_spread_rad_per_s", 197, supervisor.monitor.max_still_spread_rad_per_s, "rad/s", 0,           \
    L::kMaxGyro_rad_per_s, 0.3, 0)                                                                                   \
  P("monitor.accel_norm_tolerance_m_per_s2", 198, supervisor.monitor.accel_norm_tolerance_m_per_s2, "m/s^2", 0, 100, \
    2, 0)

// ---- what a field's C type means for the table ---------------------------------------------------------------

template <typename T>
struct EnumNames {
  static constexpr const char* const* names = nullptr;
  static constexpr uint8_t count = 0;
};
constexpr const char* kModelStructureNames[] = {"paper", "equilibrium_plane"};
constexpr const char* kDiscretizationNames[] = {"tustin", "zoh"};
constexpr const char* kFilterModelNames[] = {"constant_velocity", "paper_torque", "equilibrium_plane"};
template <>
struct EnumNames<model::ModelStructure> {
  static constexpr const char* const* names = kModelStructureNames;
  static constexpr uint8_t count = 2;
};
template <>
struct EnumNames<model::Discretization> {
  static constexpr const char* const* names = kDiscretizationNames;
  static constexpr uint8_t count = 2;
};
template <>
struct EnumNames<FilterModel> {
  static constexpr const char* const* names = kFilterModelNames;
  static constexpr uint8_t count = 3;
};
static_assert(static_cast<int>(model::ModelStructure::kEquilibriumPlane) == 1 &&
                  static_cast<int>(model::Discretization::kZeroOrderHold) == 1 &&
                  static_cast<int>(FilterModel::kEquilibriumPlane) == 2,
              "the enumerations' names are listed by value");

template <typename T>
constexpr FieldKind kind_of() {
  if constexpr (std::is_same_v<T, float>) return FieldKind::kFloat;
  if constexpr (std::is_same_v<T, double>) return FieldKind::kDouble;
  if constexpr (std::is_same_v<T, bool>) return FieldKind::kBool;
  if constexpr (std::is_enum_v<T>) return FieldKind::kEnum;
  static_assert(std::is_same_v<T, int> || std::is_same_v<T, float> || std::is_same_v<T, double> ||
                    std::is_same_v<T, bool> || std::is_enum_v<T>,
                "a parameter is a float, double, int, bool or enumeration");
  return FieldKind::kInt;
}

template <typename T>
constexpr ParamType bus_type_of() {
  if constexpr (std::is_floating_point_v<T>) return ParamType::kFloat32;
  if constexpr (std::is_same_v<T, bool>) return ParamType::kBool;
  if constexpr (std::is_enum_v<T>) return ParamType::kUint32;
  return ParamType::kInt32;
}

template <typename T>
constexpr double to_double(T v) {
  if constexpr (std::is_enum_v<T>) {
    return static_cast<double>(static_cast<int>(v));
  } else if constexpr (std::is_same_v<T, bool>) {
    return v ? 1.0 : 0.0;
  } else {
    return static_cast<double>(v);
  }
}


// The boards' images carry no names or units (core/CMakeLists.txt sets SOFTJOINT_PARAMETER_TEXT=0 there): their
// bus speaks ids, and the 97 names and units would cost about 3.5 KB of a flash budget of 96 KiB.
#ifndef SOFTJOINT_PARAMETER_TEXT
#define SOFTJOINT_PARAMETER_TEXT 1
#endif
#if SOFTJOINT_PARAMETER_TEXT
#define SJ_TEXT(TEXT) TEXT
#else
#define SJ_TEXT(TEXT) ""
#endif

#define SJ_FIELD_T(FIELD) std::remove_reference_t<decltype(std::declval<ControllerConfig&>().FIELD)>

// offsetof with a nested member: ControllerConfig is standard-layout (checked below), and GCC and Clang take the
// member designator. One generic get and set instead of two functions a parameter (3.3 KB of flash).
#define SJ_DEF_P(NAME, ID, FIELD, UNIT, MIN, MAX, DEF, FLAGS)                                                   \
  ParameterDef{static_cast<double>(MIN),                                                                        \
               static_cast<double>(MAX),                                                                        \
               to_double(static_cast<SJ_FIELD_T(FIELD)>(DEF)),                                                  \
               SJ_TEXT(NAME),                                                                                   \
               SJ_TEXT(UNIT),                                                                                   \
               EnumNames<SJ_FIELD_T(FIELD)>::names,                                                             \
               ID,                                                                                              \
               static_cast<uint16_t>(offsetof(ControllerConfig, FIELD)),                                        \
               bus_type_of<SJ_FIELD_T(FIELD)>(),                                                                \
               kind_of<SJ_FIELD_T(FIELD)>(),                                                                    \
               static_cast<uint8_t>(sizeof(SJ_FIELD_T(FIELD))),                                                 \
               EnumNames<SJ_FIELD_T(FIELD)>::count,                                                             \
               ((FLAGS) & kRO) == 0, /* persisted: every parameter the bus can set */                           \
               ((FLAGS) & kRO) != 0,                                                                            \
               ((FLAGS) & kR) != 0,                                                                             \
               true},
#define SJ_DEF_N(NAME, ID, TYPE, UNIT, MIN, MAX, DEF, FLAGS)                                                  \
  ParameterDef{static_cast<double>(MIN), static_cast<double>(MAX), static_cast<double>(DEF), SJ_TEXT(NAME), \
               SJ_TEXT(UNIT), nullptr, ID, 0, ParamType::TYPE, FieldKind::kNode, 0, 0,                      \
               ((FLAGS) & kRO) == 0, ((FLAGS) & kRO) != 0, false, true},

static_assert(std::is_standard_layout_v<ControllerConfig>, "offsetof needs a standard-layout ControllerConfig");
static_assert(sizeof(ControllerConfig) <= 65535, "offsets are 16-bit");
static_assert(sizeof(model::ModelStructure) == sizeof(int) && sizeof(model::Discretization) == sizeof(int) &&
                  sizeof(FilterModel) == 1,
              "get/set read an enumeration as 1 or sizeof(int) bytes");

// constexpr: the table is constant data (flash on the boards), never built by code at start-up.
constexpr ParameterDef kTable[] = {SOFTJOINT_PARAMETERS(SJ_DEF_P, SJ_DEF_N)};
constexpr std::size_t kCount = sizeof(kTable) / sizeof(kTable[0]);

#undef SJ_DEF_P
#undef SJ_DEF_N

}  // namespace

// The defaults: every field the table names, from the table (the rest keep their structs' own defaults). A loop
// over the table rather than one assignment a field: 97 stores and their constants cost 1 KB of the firmware's
// flash. set(default_value) is exact: the default is the field's own value, converted to double and back.
ControllerConfig::ControllerConfig() {
  for (const ParameterDef& p : kTable) {
    if (p.fills_config()) p.set(this, p.default_value);
  }
}

// The field's bytes through memcpy (no aliasing assumptions); an enumeration by its underlying type's size.
double ParameterDef::get(const ControllerConfig& config) const {
  const unsigned char* at = reinterpret_cast<const unsigned char*>(&config) + offset;
  switch (kind) {
    case FieldKind::kFloat: { float v; std::memcpy(&v, at, sizeof v); return static_cast<double>(v); }
    case FieldKind::kDouble: { double v; std::memcpy(&v, at, sizeof v); return v; }
    case FieldKind::kInt: { int v; std::memcpy(&v, at, sizeof v); return static_cast<double>(v); }
    case FieldKind::kBool: { bool v; std::memcpy(&v, at, sizeof v); return v ? 1.0 : 0.0; }
    case FieldKind::kEnum: {
      if (field_bytes == 1) { uint8_t v; std::memcpy(&v, at, 1); return static_cast<double>(v); }
      int v; std::memcpy(&v, at, sizeof v); return static_cast<double>(v);
    }
    case FieldKind::kNode: break;
  }
  return 0.0;
}

void ParameterDef::set(ControllerConfig* config, double value) const {
  unsigned char* at = reinterpret_cast<unsigned char*>(config) + offset;
  switch (kind) {
    case FieldKind::kFloat: { const float v = static_cast<float>(value); std::memcpy(at, &v, sizeof v); return; }
    case FieldKind::kDouble: std::memcpy(at, &value, sizeof value); return;
    case FieldKind::kInt: { const int v = static_cast<int>(value); std::memcpy(at, &v, sizeof v); return; }
    case FieldKind::kBool: { const bool v = value != 0.0; std::memcpy(at, &v, sizeof v); return; }
    case FieldKind::kEnum: {
      if (field_bytes == 1) { const uint8_t v = static_cast<uint8_t>(value); std::memcpy(at, &v, 1); return; }
      const int v = static_cast<int>(value); std::memcpy(at, &v, sizeof v); return;
    }
    case FieldKind::kNode: return;
  }
}

const char* to_string(ParamType type) {
  switch (type) {
    case ParamType::kFloat32: return "float32";
    case ParamType::kUint32: return "uint32";
    case ParamType::kInt32: return "int32";
    case ParamType::kBool: return "bool";
  }
  return "?";
}

const ParameterDef* parameters() { return kTable; }
std::size_t parameter_count() { return kCount; }

const ParameterDef* find_parameter(uint16_t bus_id) {
  for (const ParameterDef& p : kTable) {
    if (p.bus_id == bus_id) return &p;
  }
  return nullptr;
}

const ParameterDef* find_parameter(const char* name) {
  if (name == nullptr) return nullptr;
  for (const ParameterDef& p : kTable) {
    if (std::strcmp(p.name, name) == 0) return &p;
  }
  return nullptr;
}

protocol::ParamStatus check_parameter_value(const ParameterDef& def, double value) {
  // Written so that NaN fails the comparison and lands in kOutOfRange.
  if (!(value >= def.min && value <= def.max)) return protocol::ParamStatus::kOutOfRange;
  if (def.type != ParamType::kFloat32 && std::floor(value) != value) return protocol::ParamStatus::kNotInteger;
  return protocol::ParamStatus::kOk;
}

protocol::ParamStatus check_parameter_set(const ParameterDef& def, double value, bool armed) {
  if (def.read_only) return protocol::ParamStatus::kReadOnly;
  if (armed && def.disarmed_only) return protocol::ParamStatus::kBusyArmed;
  return check_parameter_value(def, value);
}

std::size_t persisted_parameter_count() {
  std::size_t n = 0;
  for (const ParameterDef& p : kTable) n += p.persisted ? 1u : 0u;
  return n;
}

uint32_t default_configuration_hash() {
  uint32_t h = 2166136261u;
  auto byte = [&h](uint8_t b) {
    h ^= b;
    h *= 16777619u;
  };
  for (const ParameterDef& p : kTable) {
    byte(static_cast<uint8_t>(p.bus_id & 0xFFu));
    byte(static_cast<uint8_t>(p.bus_id >> 8));
    uint64_t bits = 0;
    std::memcpy(&bits, &p.default_value, sizeof bits);
    for (int i = 0; i < 8; ++i) byte(static_cast<uint8_t>(bits >> (8 * i)));
  }
  return (h >> 24) ^ (h & 0xFFFFFFu);
}

}  // namespace softjoint::joint
