// Every core algorithm once, on fixed inputs (see core_selfcheck.hpp).
//
// Adding an algorithm: write one `void check_<module>(Printer& out)` below that runs it on fixed inputs and prints
// its outputs with out.value("<module>.<quantity>", x), and call it from run_selfcheck(). Labels must be unique
// and printed in the same order on both sides (no branching on the platform). Only core headers here: the file is
// compiled for the host and for the firmware.

#include "core_selfcheck.hpp"

#include <cmath>
#include <limits>

#include "softjoint/control/pid.hpp"
#include "softjoint/control/stiffness_targets.hpp"
#include "softjoint/estimation/imu_sample.hpp"
#include "softjoint/estimation/joint_filter.hpp"
#include "softjoint/estimation/model_coupling.hpp"
#include "softjoint/estimation/tilt_filter.hpp"
#include "softjoint/joint/joint_state_machine.hpp"
#include "softjoint/joint/safety_supervisor.hpp"
#include "softjoint/model/joint_model.hpp"
#include "softjoint/protocol/messages.hpp"

namespace softjoint::selfcheck {
namespace {

using softjoint::fw::Printer;

template <typename Derived>
void print_matrix(Printer& out, const char* label, const Eigen::MatrixBase<Derived>& m) {
  // "<label>[r][c] value", one line per entry.
  char name[64];
  for (int r = 0; r < m.rows(); ++r) {
    for (int c = 0; c < m.cols(); ++c) {
      int n = 0;
      for (const char* p = label; *p != '\0' && n < 48; ++p) name[n++] = *p;
      name[n++] = '[';
      name[n++] = static_cast<char>('0' + r);
      name[n++] = ']';
      name[n++] = '[';
      name[n++] = static_cast<char>('0' + c);
      name[n++] = ']';
      name[n] = '\0';
      out.value(name, m(r, c));
    }
  }
}

// core/model: validation, the continuous model, both discretizations, the controllability test, and the
// float model stepped through a pressure step (what the firmware does every tick).
void check_model(Printer& out) {
  using namespace softjoint::model;
  JointParams params;
  out.value("model.validate", static_cast<std::int32_t>(validate(params)));
  const ContinuousModel continuous = continuous_model(params);
  print_matrix(out, "model.A", continuous.A);
  print_matrix(out, "model.B", continuous.B);
  out.value("model.controllable", is_controllable(continuous.A, continuous.B));

  DiscreteModel<double> tustin;
  out.value("model.tustin.status", static_cast<std::int32_t>(discretize(continuous, 1e-3, Discretization::kTustin,
                                                                      &tustin)));
  print_matrix(out, "model.tustin.Ad", tustin.Ad);
  print_matrix(out, "model.tustin.Bd", tustin.Bd);
  DiscreteModel<double> zoh;
  out.value("model.zoh.status",
            static_cast<std::int32_t>(discretize(continuous, 1e-3, Discretization::kZeroOrderHold, &zoh)));
  print_matrix(out, "model.zoh.Ad", zoh.Ad);
  print_matrix(out, "model.zoh.Bd", zoh.Bd);

  const DiscreteModel<float> model = tustin.cast<float>();
  StateVector<float> x = StateVector<float>::Zero();
  const InputVector<float> u(20.0f, 5.0f);  // kPa
  for (int k = 0; k < 500; ++k) x = model.step(x, u);
  print_matrix(out, "model.step500.x", x);
}

// core/estimation/imu_sample: the accelerometer angle in all four quadrants.
void check_imu(Printer& out) {
  using softjoint::estimation::accel_angle_rad;
  out.value("imu.accel_angle.q1", accel_angle_rad(-3.0f, 9.0f));
  out.value("imu.accel_angle.q2", accel_angle_rad(-9.0f, -3.0f));
  out.value("imu.accel_angle.q3", accel_angle_rad(4.0f, -8.0f));
  out.value("imu.accel_angle.q4", accel_angle_rad(7.0f, 6.0f));
}

// core/estimation: both Kalman filters, in float, over 600 steps at 1 kHz of the joint model's own response to a
// pressure step (so that the 3-state filter's model-based prediction is right), seen by a noise-free IMU at
// r = 0.3 m with a 0.02 rad/s gyro bias; one NaN gyro sample and one implausible accelerometer sample are in the
// stream (both sides must count and refuse them). The check is about host/firmware agreement, not accuracy: the
// 2-state tilt filter ignores link acceleration, and in this fast step (150 rad/s^2 at first) it accepts the
// accelerometer angle while it is ~0.5 rad wrong and then gates the correct samples for the rest of the run.
void check_estimation(Printer& out) {
  using namespace softjoint::estimation;
  using softjoint::model::kP0;
  using softjoint::model::kP1;
  using softjoint::model::kTheta;
  using softjoint::model::kThetaDot;
  const float r_m = 0.3f;
  const float bias_rad_per_s = 0.02f;
  const float dt_s = 1e-3f;

  const softjoint::model::ContinuousModel continuous = softjoint::model::continuous_model(softjoint::model::JointParams{});
  softjoint::model::DiscreteModel<double> tustin;
  softjoint::model::discretize(continuous, 1e-3, softjoint::model::Discretization::kTustin, &tustin);
  const softjoint::model::DiscreteModel<float> plant = tustin.cast<float>();
  const softjoint::model::StateMatrix<float> A = continuous.A.cast<float>();
  const softjoint::model::InputMatrix<float> B = continuous.B.cast<float>();

  TiltFilterParams<float> tilt_params;
  tilt_params.extra_accel_angle_sigma_rad = 0.01f;
  out.value("tilt.validate", static_cast<std::int32_t>(validate(tilt_params)));
  TiltFilterState<float> tilt = tilt_filter_reset(tilt_params, 0.0f);

  JointFilterParams<float> joint_params;
  const ModelAccelRow<float> row = accel_row_from_model<float>(continuous);
  apply_accel_row(row, &joint_params);
  out.value("joint_filter.validate", static_cast<std::int32_t>(validate(joint_params)));
  JointFilterState<float> joint = joint_filter_reset(joint_params, 0.0f);

  softjoint::model::StateVector<float> x = softjoint::model::StateVector<float>::Zero();
  const softjoint::model::InputVector<float> u(30.0f, 10.0f);  // kPa
  TiltFilterOutput<float> tilt_out{};
  JointFilterOutput<float> joint_out{};
  for (int k = 1; k <= 600; ++k) {
    const float thetaddot = A.row(kThetaDot).dot(x) + B.row(kThetaDot).dot(u);
    ImuSample imu;
    imu.gyro_z_rad_per_s = x(kThetaDot) + bias_rad_per_s;
    imu.accel_x_m_per_s2 = -kGravity_m_per_s2 * std::sin(x(kTheta)) + r_m * thetaddot;
    imu.accel_y_m_per_s2 = kGravity_m_per_s2 * std::cos(x(kTheta)) - r_m * x(kThetaDot) * x(kThetaDot);
    if (k == 200) imu.gyro_z_rad_per_s = std::numeric_limits<float>::quiet_NaN();
    if (k == 400) imu.accel_y_m_per_s2 = 40.0f;
    tilt_out = tilt_filter_step(tilt, tilt_params, imu, dt_s);
    JointFilterInput<float> input;
    input.imu = imu;
    input.drive_rad_per_s2 = row.drive_rad_per_s2(x(kP0), x(kP1), u(0), u(1));
    joint_out = joint_filter_step(joint, joint_params, input, dt_s);
    x = plant.step(x, u);
  }
  out.value("estimation.true_theta_rad", x(kTheta));
  out.value("tilt.theta_rad", tilt_out.theta_rad);
  out.value("tilt.bias_rad_per_s", tilt_out.gyro_bias_rad_per_s);
  out.value("tilt.theta_sigma_rad", tilt_out.theta_sigma_rad);
  out.value("tilt.rejected_gyro", tilt.rejected.gyro_non_finite);
  out.value("tilt.rejected_accel", tilt.rejected.accel_norm_out_of_range);
  out.value("tilt.gated_accel", tilt.rejected.accel_gated);
  out.value("joint_filter.theta_rad", joint_out.theta_rad);
  out.value("joint_filter.thetadot_rad_per_s", joint_out.thetadot_rad_per_s);
  out.value("joint_filter.bias_rad_per_s", joint_out.gyro_bias_rad_per_s);
  out.value("joint_filter.theta_sigma_rad", joint_out.theta_sigma_rad);
  out.value("joint_filter.rejected_gyro", joint.rejected.gyro_non_finite);
  out.value("joint_filter.rejected_accel", joint.rejected.accel_norm_out_of_range);
  out.value("joint_filter.gated_accel", joint.rejected.accel_gated);
}

// core/control/pid: one bladder's pressure loop, in float as on the firmware, following a setpoint step on a
// first-order pressure plant long enough to saturate and come back (the anti-windup path runs too).
void check_pid(Printer& out) {
  using namespace softjoint::control;
  PidParams<float> params;
  params.kp_per_kPa = 0.05f;
  params.ki_per_kPa_s = 0.8f;
  params.kd_s_per_kPa = 0.001f;
  params.derivative_filter_s = 0.005f;
  PressurePid<float> pid;
  out.value("pid.configure", static_cast<std::int32_t>(pid.configure(params)));
  float pressure_kPa = 0.0f;
  float command = 0.0f;
  const float dt_s = 1e-3f;
  for (int k = 0; k < 300; ++k) {
    const float setpoint_kPa = k < 150 ? 60.0f : 20.0f;
    command = pid.step(setpoint_kPa, pressure_kPa, dt_s);
    pressure_kPa += dt_s * (400.0f * command - 5.0f * pressure_kPa);  // valve flow minus leak, kPa/s
  }
  out.value("pid.command", command);
  out.value("pid.pressure_kPa", pressure_kPa);
  out.value("pid.integral", pid.state().integral);
  out.value("pid.derivative", pid.state().derivative);
}

// core/control/stiffness_targets: consistent targets on the model's plane (offset 0.05 rad), both sides of the
// balanced angle, and a goal beyond the plane's reach (clamped).
void check_stiffness_targets(Printer& out) {
  using namespace softjoint::control;
  StiffnessTargetParams<double> params_double;
  out.value("stiffness.make_params", static_cast<std::int32_t>(make_stiffness_target_params(
                                         softjoint::model::JointParams{}, StiffnessLimits{}, &params_double)));
  const StiffnessTargetParams<float> params = params_double.cast<float>();
  const float goals_rad[] = {0.4f, -0.3f, 2.5f};
  const char* labels[][3] = {{"stiffness.pos.status", "stiffness.pos.p_t0", "stiffness.pos.p_t1"},
                             {"stiffness.neg.status", "stiffness.neg.p_t0", "stiffness.neg.p_t1"},
                             {"stiffness.clamped.status", "stiffness.clamped.p_t0", "stiffness.clamped.p_t1"}};
  for (int i = 0; i < 3; ++i) {
    PressureTargets<float> targets;
    out.value(labels[i][0], static_cast<std::int32_t>(compute_pressure_targets(params, goals_rad[i], 50.0f,
                                                                                 0.05f, &targets)));
    out.value(labels[i][1], targets.p_t0_kPa);
    out.value(labels[i][2], targets.p_t1_kPa);
  }
}

// core/joint: the safety supervisor's fault bits for stale and over-pressure inputs, and the state machine
// through boot, arm, a closed-loop mode, a latched fault and its reset.
void check_joint(Printer& out) {
  using namespace softjoint::joint;
  const SupervisorParams params;
  out.value("supervisor.validate", static_cast<std::int32_t>(validate(params)));
  SupervisorInputs inputs;
  inputs.now_us = 1'000'000;
  inputs.last_command_us = 990'000;
  inputs.last_pressure_us = 999'500;
  inputs.last_imu_us = 990'000;  // 10 ms old: stale
  inputs.pressure_kPa[0] = 150.0f;  // over pressure
  inputs.pressure_kPa[1] = 40.0f;
  inputs.imu.accel_y_m_per_s2 = 9.8f;
  inputs.armed = true;
  out.value("supervisor.faults", static_cast<std::uint32_t>(active_faults(params, inputs)));

  JointStateMachine machine;
  machine.finish_boot(true);
  out.value("state_machine.arm", static_cast<std::int32_t>(machine.arm()));
  out.value("state_machine.set_mode", static_cast<std::int32_t>(machine.set_mode(2)));
  out.value("state_machine.state", static_cast<std::int32_t>(machine.state()));
  machine.latch_faults(kFaultOverPressure);
  out.value("state_machine.safe_action", static_cast<std::int32_t>(machine.safe_action()));
  out.value("state_machine.reset_refused", static_cast<std::int32_t>(machine.reset_faults(kFaultOverPressure)));
  out.value("state_machine.reset", static_cast<std::int32_t>(machine.reset_faults(0)));
  out.value("state_machine.final_state", static_cast<std::int32_t>(machine.state()));
}

// core/protocol: a telemetry frame encoded (scaling, rounding, packing) and decoded back.
void check_protocol(Printer& out) {
  using namespace softjoint::protocol;
  TelemetryState telemetry;
  telemetry.theta_rad = 0.61234f;
  telemetry.thetadot_rad_per_s = -1.2345f;
  telemetry.pressure_0_kPa = 87.654f;
  telemetry.pressure_1_kPa = 12.341f;
  CanFrame frame;
  out.value("protocol.encode", static_cast<std::int32_t>(encode(3, telemetry, &frame)));
  out.value("protocol.id", frame.id);
  out.value("protocol.dlc", static_cast<std::uint32_t>(frame.dlc));
  std::uint32_t low = 0;
  std::uint32_t high = 0;
  for (int i = 0; i < 4; ++i) {
    low |= static_cast<std::uint32_t>(frame.data[i]) << (8 * i);
    high |= static_cast<std::uint32_t>(frame.data[i + 4]) << (8 * i);
  }
  out.value("protocol.data_low", low);
  out.value("protocol.data_high", high);
  TelemetryState decoded;
  out.value("protocol.decode", static_cast<std::int32_t>(decode(frame, 3, &decoded)));
  out.value("protocol.theta_rad", decoded.theta_rad);
  out.value("protocol.thetadot_rad_per_s", decoded.thetadot_rad_per_s);
  out.value("protocol.pressure_0_kPa", decoded.pressure_0_kPa);
  out.value("protocol.pressure_1_kPa", decoded.pressure_1_kPa);
}

}  // namespace

void run_selfcheck(Printer& out) {
  out.line("selfcheck begin");
  check_model(out);
  check_imu(out);
  check_estimation(out);
  check_pid(out);
  check_stiffness_targets(out);
  check_joint(out);
  check_protocol(out);
  out.line("selfcheck end");
}

}  // namespace softjoint::selfcheck
