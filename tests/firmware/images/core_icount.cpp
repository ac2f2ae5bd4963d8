// fw_core_icount: instructions per call of the core's per-tick pieces on the Cortex-M4F (mps2_an386 under
// -icount shift=0), printed as "<label> <instructions>". A benchmark, not a test: run it with
//   /usr/bin/python3 tools/qemu/run_image.py build/firmware/images/fw_core_icount.elf
// Each figure is the average over kRepeats calls after one warm-up call; it includes the loop's few instructions
// per call, and averaging turns the counter's resolution of 40 instructions into 0.4 per call.
#include <cstdint>

#include "softjoint/control/pid.hpp"
#include "softjoint/control/stiffness_targets.hpp"
#include "softjoint/estimation/joint_filter.hpp"
#include "softjoint/estimation/model_coupling.hpp"
#include "softjoint/estimation/tilt_filter.hpp"
#include "softjoint/joint/safety_supervisor.hpp"
#include "softjoint/model/joint_model.hpp"
#include "softjoint/protocol/messages.hpp"
#include "softjoint_fw/instruction_counter.hpp"
#include "softjoint_fw/semihosting.hpp"

namespace {

constexpr std::uint32_t kRepeats = 100;

// Average instructions of f() over kRepeats calls (the loop adds ~3 instructions per call).
template <typename F>
std::uint64_t per_call(F&& f) {
  f();  // warm-up: nothing is cached in QEMU, but it keeps first-call effects out of the count
  const std::uint64_t total = softjoint::fw::icount::count([&] {
    for (std::uint32_t i = 0; i < kRepeats; ++i) f();
  });
  return total / kRepeats;
}

// Keeps results alive so that the optimizer cannot drop the measured work.
volatile float g_sink = 0.0f;

}  // namespace

int main() {
  using namespace softjoint;
  fw::semihosting::ConsolePrinter out;
  fw::icount::start();

  control::PidParams<float> pid_params;
  pid_params.kp_per_kPa = 0.05f;
  pid_params.ki_per_kPa_s = 0.8f;
  pid_params.kd_s_per_kPa = 0.001f;
  pid_params.derivative_filter_s = 0.005f;
  control::PidState<float> pid_state;
  volatile float measured_kPa = 30.0f;
  out.value("icount.pid_step", per_call([&] {
    g_sink = control::pid_step(&pid_state, pid_params, 40.0f, measured_kPa, 1e-3f);
  }));

  model::DiscreteModel<double> tustin;
  model::discretize(model::continuous_model(model::JointParams{}), 1e-3, model::Discretization::kTustin, &tustin);
  const model::DiscreteModel<float> discrete = tustin.cast<float>();
  model::StateVector<float> x = model::StateVector<float>::Zero();
  const model::InputVector<float> u(20.0f, 5.0f);
  out.value("icount.model_step_float", per_call([&] {
    x = discrete.step(x, u);
    g_sink = x(0);
  }));

  // The filters at rest, every sample accepted (the common case of the 1 kHz tick).
  estimation::ImuSample at_rest;
  at_rest.gyro_z_rad_per_s = 0.001f;
  at_rest.accel_y_m_per_s2 = estimation::kGravity_m_per_s2;
  estimation::TiltFilterParams<float> tilt_params;
  estimation::TiltFilterState<float> tilt = estimation::tilt_filter_reset(tilt_params, 0.0f);
  out.value("icount.tilt_filter_step", per_call([&] {
    g_sink = estimation::tilt_filter_step(tilt, tilt_params, at_rest, 1e-3f).theta_rad;
  }));
  estimation::JointFilterParams<float> joint_params;
  estimation::apply_accel_row(estimation::accel_row_from_model<float>(model::continuous_model(model::JointParams{})),
                              &joint_params);
  estimation::JointFilterState<float> joint = estimation::joint_filter_reset(joint_params, 0.0f);
  estimation::JointFilterInput<float> joint_input;
  joint_input.imu = at_rest;
  out.value("icount.joint_filter_step", per_call([&] {
    g_sink = estimation::joint_filter_step(joint, joint_params, joint_input, 1e-3f).theta_rad;
  }));

  control::StiffnessTargetParams<double> st_double;
  control::make_stiffness_target_params(model::JointParams{}, control::StiffnessLimits{}, &st_double);
  const control::StiffnessTargetParams<float> st = st_double.cast<float>();
  volatile float goal_rad = 0.4f;
  out.value("icount.pressure_targets", per_call([&] {
    control::PressureTargets<float> targets;
    control::compute_pressure_targets(st, static_cast<float>(goal_rad), 50.0f, 0.05f, &targets);
    g_sink = targets.p_t1_kPa;
  }));

  const joint::SupervisorParams sup;
  joint::SupervisorInputs inputs;
  inputs.now_us = 1'000'000;
  inputs.last_command_us = 999'000;
  inputs.last_pressure_us = 999'500;
  inputs.last_imu_us = 999'500;
  inputs.imu.accel_y_m_per_s2 = 9.8f;
  inputs.armed = true;
  out.value("icount.supervisor", per_call([&] { g_sink = static_cast<float>(joint::active_faults(sup, inputs)); }));

  protocol::TelemetryState telemetry;
  telemetry.theta_rad = 0.5f;
  telemetry.pressure_0_kPa = 80.0f;
  out.value("icount.telemetry_encode_decode", per_call([&] {
    protocol::CanFrame frame;
    protocol::encode(3, telemetry, &frame);
    protocol::TelemetryState back;
    protocol::decode(frame, 3, &back);
    g_sink = back.theta_rad;
  }));

  // Design-time, in software double: how long a parameter change costs on the target.
  model::DiscreteModel<double> redo;
  out.value("icount.discretize_tustin_double", per_call([&] {
    model::discretize(model::continuous_model(model::JointParams{}), 1e-3, model::Discretization::kTustin, &redo);
    g_sink = static_cast<float>(redo.Ad(0, 0));
  }));
  out.value("icount.discretize_zoh_double", per_call([&] {
    model::discretize(model::continuous_model(model::JointParams{}), 1e-3, model::Discretization::kZeroOrderHold,
                      &redo);
    g_sink = static_cast<float>(redo.Ad(0, 0));
  }));
  return 0;
}
