#include "softjoint/control/pid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace softjoint::control {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// First-order pressure plant Pdot = -P / tau + k u, advanced exactly over dt with u held (zero-order hold),
// so that the only approximation in these tests is the controller's own.
struct FirstOrderPlant {
  double tau_s = 0.5;
  double gain_kPa_per_s = 300.0;  // u = 1 settles at k tau = 150 kPa
  double pressure_kPa = 0.0;
  void advance(double u, double dt_s) {
    const double decay = std::exp(-dt_s / tau_s);
    pressure_kPa = pressure_kPa * decay + gain_kPa_per_s * tau_s * (1.0 - decay) * u;
  }
};

// The same PI law with the output clamped but the integral always running: the textbook windup.
struct NaivePi {
  double kp, ki, integral = 0.0;
  double step(double setpoint, double measured, double dt) {
    const double e = setpoint - measured;
    double u = kp * e + integral;
    u = u > 1.0 ? 1.0 : (u < -1.0 ? -1.0 : u);
    integral += ki * e * dt;
    return u;
  }
};

PidParams<double> loop_params() {
  PidParams<double> p;
  p.kp_per_kPa = 0.04;  // closed loop with the plant above: s^2 + 14 s + 120, zeta ~ 0.64
  p.ki_per_kPa_s = 0.4;
  return p;
}

// What happened after the setpoint dropped: the last time the pressure was more than 2 kPa from the new
// setpoint (the recovery time), and the extremes reached.
struct Recovery {
  double settle_s = 0.0;
  double max_kPa = -kInf;
  double min_kPa = kInf;
};

constexpr double kDt = 1e-3;

TEST(Pid, ValidationNamesEveryBadParameter) {
  PidParams<double> p = loop_params();
  EXPECT_EQ(validate(p), PidParamsStatus::kOk);
  EXPECT_STREQ(to_string(validate(p)), "ok");

  p = loop_params();
  p.kd_s_per_kPa = kNaN;
  EXPECT_EQ(validate(p), PidParamsStatus::kNonFinite);
  p = loop_params();
  p.output_max = kInf;
  EXPECT_EQ(validate(p), PidParamsStatus::kNonFinite);
  p = loop_params();
  p.ki_per_kPa_s = -0.1;
  EXPECT_EQ(validate(p), PidParamsStatus::kNegativeGain);
  p = loop_params();
  p.kp_per_kPa = -0.1;
  EXPECT_EQ(validate(p), PidParamsStatus::kNegativeGain);
  p = loop_params();
  p.derivative_filter_s = -1e-3;
  EXPECT_EQ(validate(p), PidParamsStatus::kNegativeFilterTime);
  p = loop_params();
  p.output_min = 0.5;
  p.output_max = 0.5;
  EXPECT_EQ(validate(p), PidParamsStatus::kEmptyOutputRange);
  p = loop_params();
  p.output_min = -1.5;
  EXPECT_EQ(validate(p), PidParamsStatus::kOutputOutsideValveRange);
  p = loop_params();
  p.output_max = 1.01;
  EXPECT_EQ(validate(p), PidParamsStatus::kOutputOutsideValveRange);
  EXPECT_NE(std::string(to_string(PidParamsStatus::kOutputOutsideValveRange)).find("[-1, 1]"),
            std::string::npos);
}

// Hand-computed sequence: kp = 0.1 /kPa, ki = 2 /(kPa s), kd = 0.01 s/kPa, T_f = 4 ms, dt = 1 ms, so the
// derivative filter pole is T_f / (T_f + dt) = 0.8 and a 1 kPa measurement rise gives D = -0.01 / 0.005 = -2.
template <typename Scalar>
void expect_hand_computed_sequence(double tol) {
  PidParams<Scalar> p;
  p.kp_per_kPa = Scalar(0.1);
  p.ki_per_kPa_s = Scalar(2);
  p.kd_s_per_kPa = Scalar(0.01);
  p.derivative_filter_s = Scalar(0.004);
  ASSERT_EQ(validate(p), PidParamsStatus::kOk);
  PidState<Scalar> s;
  struct Row {
    double sp, y, ff, u, integral_after;
  };
  const Row rows[] = {
      // e = 6, no derivative on the first step: u = 0.6; I += 2*6*0.001
      {10, 4, 0, 0.6, 0.012},
      // e = 5, D = -0.01*1/0.005 = -2: v = 0.012 + 0.5 - 2 = -1.488 -> -1; increment +0.01 unwinds: allowed
      {10, 5, 0, -1.0, 0.022},
      // D = 0.8*(-2) = -1.6: v = 0.022 + 0.5 - 1.6 = -1.078 -> -1
      {10, 5, 0, -1.0, 0.032},
      // D = -1.28: v = 0.032 + 0.5 - 1.28 = -0.748
      {10, 5, 0, -0.748, 0.042},
      // e = 6.5, ff = 0.3, D = (0.004*(-1.28) - 0.01*0.5)/0.005 = -2.024: v = 0.042+0.65+0.3-2.024 = -1.032
      // -> -1
      {12, 5.5, 0.3, -1.0, 0.055},
      // D = -1.6192: v = 0.055 + 0.65 + 0.3 - 1.6192 = -0.6142
      {12, 5.5, 0.3, -0.6142, 0.068},
      // e = 34.5, D = -1.29536: v = 0.068 + 3.45 + 0.3 - 1.29536 = 2.52264 -> 1; increment > 0: frozen
      {40, 5.5, 0.3, 1.0, 0.068},
      // D = -1.036288: v = 2.781712 -> 1; frozen
      {40, 5.5, 0.3, 1.0, 0.068},
      // e = -5.5, D = -0.8290304: v = 0.068 - 0.55 - 0.8290304 = -1.3110304 -> -1; increment < 0: frozen
      {0, 5.5, 0, -1.0, 0.068},
  };
  int k = 0;
  for (const Row& r : rows) {
    const Scalar u = pid_step(&s, p, Scalar(r.sp), Scalar(r.y), Scalar(0.001), Scalar(r.ff));
    EXPECT_NEAR(static_cast<double>(u), r.u, tol) << "step " << k;
    EXPECT_NEAR(static_cast<double>(s.integral), r.integral_after, tol) << "step " << k;
    EXPECT_EQ(s.last_status, PidStepStatus::kOk);
    ++k;
  }
  EXPECT_NEAR(static_cast<double>(s.derivative), -0.8290304, tol);
}

TEST(Pid, ExactDiscreteOutputsForKnownInputs) { expect_hand_computed_sequence<double>(1e-12); }
TEST(Pid, FloatMatchesTheHandComputedOutputs) { expect_hand_computed_sequence<float>(2e-6); }

TEST(Pid, NoDerivativeKickOnSetpointStep) {
  PidParams<double> p;
  p.kp_per_kPa = 0.01;
  p.kd_s_per_kPa = 0.02;  // a derivative on the error would add 0.02 * 30 / 0.003 = 200 on this step
  p.derivative_filter_s = 0.002;
  PidState<double> s;
  for (int k = 0; k < 5; ++k) EXPECT_DOUBLE_EQ(pid_step(&s, p, 50.0, 50.0, kDt), 0.0);
  const double u = pid_step(&s, p, 80.0, 50.0, kDt);
  EXPECT_NEAR(u, 0.01 * 30.0, 1e-15);
  EXPECT_EQ(s.derivative, 0.0);
  // The measurement does drive the derivative: a 1 kPa rise gives -kd / (T_f + dt), then decays by
  // T_f/(T_f+dt).
  const double u_rise = pid_step(&s, p, 80.0, 51.0, kDt);
  EXPECT_NEAR(s.derivative, -0.02 / 0.003, 1e-12);
  EXPECT_NEAR(u_rise, std::max(-1.0, 0.29 - 0.02 / 0.003), 1e-12);
  pid_step(&s, p, 80.0, 51.0, kDt);
  EXPECT_NEAR(s.derivative, -0.02 / 0.003 * (2.0 / 3.0), 1e-12);
}

TEST(Pid, IntegralRemovesSteadyStateErrorOnTheFirstOrderPlant) {
  const PidParams<double> p = loop_params();
  PidState<double> s;
  FirstOrderPlant plant;
  for (int k = 0; k < 5000; ++k) plant.advance(pid_step(&s, p, 100.0, plant.pressure_kPa, kDt), kDt);
  EXPECT_NEAR(plant.pressure_kPa, 100.0, 1e-3);
  // At rest the command is all integral: u = P / (k tau) = 100 / 150.
  EXPECT_NEAR(s.integral, 100.0 / 150.0, 1e-4);
}

// Runs `controller(setpoint, measured)` on the plant: `setpoint_high` (unreachable: the plant tops out at
// 150 kPa) for 3 s, then 100 kPa for 6 s, and measures the recovery to within 2 kPa of 100 kPa.
template <typename Controller, typename WhileSaturated>
Recovery saturate_then_lower(Controller&& controller, WhileSaturated&& while_saturated) {
  FirstOrderPlant plant;
  for (int k = 0; k < 3000; ++k) {
    plant.advance(controller(200.0, plant.pressure_kPa), kDt);
    while_saturated();
  }
  EXPECT_GT(plant.pressure_kPa, 140.0);  // the valve really was saturated open
  Recovery r;
  double last_outside_s = 0.0;
  for (int k = 1; k <= 6000; ++k) {
    plant.advance(controller(100.0, plant.pressure_kPa), kDt);
    r.max_kPa = std::max(r.max_kPa, plant.pressure_kPa);
    r.min_kPa = std::min(r.min_kPa, plant.pressure_kPa);
    if (std::abs(plant.pressure_kPa - 100.0) > 2.0) last_outside_s = k * kDt;
  }
  r.settle_s = last_outside_s;
  return r;
}

TEST(Pid, NoWindupWhenTheValveSaturatesOnAnUnreachableSetpoint) {
  const PidParams<double> p = loop_params();
  PidState<double> s;
  double integral_max = -kInf;
  const Recovery anti = saturate_then_lower([&](double sp, double y) { return pid_step(&s, p, sp, y, kDt); },
                                            [&] { integral_max = std::max(integral_max, s.integral); });
  NaivePi naive{p.kp_per_kPa, p.ki_per_kPa_s};
  double naive_integral_max = -kInf;
  const Recovery wound =
      saturate_then_lower([&](double sp, double y) { return naive.step(sp, y, kDt); },
                          [&] { naive_integral_max = std::max(naive_integral_max, naive.integral); });
  RecordProperty("anti_windup_recovery_s", std::to_string(anti.settle_s));
  RecordProperty("naive_recovery_s", std::to_string(wound.settle_s));
  std::printf("recovery to +-2 kPa: anti-windup %.3f s (min %.1f kPa), naive %.3f s (max I %.1f)\n",
              anti.settle_s, anti.min_kPa, wound.settle_s, naive_integral_max);

  // kp * 200 kPa = 8 saturates from the first sample, so the clamped integral never grows at all; the naive
  // one integrates ~50-200 kPa of error for 3 s (I ~ 0.4 * 3 * 60 ~ 70) and must unwind at ki * 50 kPa =
  // 20/s.
  EXPECT_LE(integral_max, 0.0);
  // With anti-windup the valve vents at once: the closed loop (time constants ~0.1 s) is within 2 kPa in
  // well under a second, and the pressure never rises above where it was when the setpoint dropped.
  EXPECT_LT(anti.settle_s, 0.6);
  EXPECT_LT(anti.max_kPa, 150.0);
  // The price of conditional integration: the integral was frozen at 0 while saturated, but holding 100 kPa
  // needs I = 100/150 = 0.67, so the loop undershoots while the integral catches up. It stays bounded (the
  // linear loop's response to a 50 kPa initial error with zeta ~ 0.64 is ~12 kPa).
  EXPECT_GT(anti.min_kPa, 100.0 - 15.0);
  // The naive integrator holds the valve open for seconds and the pressure stays near 150 kPa meanwhile.
  EXPECT_GT(wound.settle_s, 2.5);
  EXPECT_GT(wound.settle_s, 5.0 * anti.settle_s);
}

TEST(Pid, IntegralNeverMovesTowardsTheSaturatedLimit) {
  const PidParams<double> p = loop_params();
  PidState<double> s;
  FirstOrderPlant plant;
  for (int k = 0; k < 4000; ++k) plant.advance(pid_step(&s, p, 100.0, plant.pressure_kPa, kDt), kDt);
  const double integral_at_entry = s.integral;
  // Saturate high (unreachable 200 kPa), then low (a vacuum the vent cannot reach with limits [-0.5, 0.8]).
  for (int k = 0; k < 2000; ++k) {
    const double u = pid_step(&s, p, 200.0, plant.pressure_kPa, kDt);
    EXPECT_EQ(u, 1.0);
    EXPECT_LE(s.integral, integral_at_entry);
    plant.advance(u, kDt);
  }
  PidParams<double> narrow = p;
  narrow.output_min = -0.5;
  narrow.output_max = 0.8;
  ASSERT_EQ(validate(narrow), PidParamsStatus::kOk);
  double previous_integral = s.integral;
  for (int k = 0; k < 2000; ++k) {
    const double u = pid_step(&s, narrow, -400.0, plant.pressure_kPa, kDt);
    EXPECT_GE(u, -0.5);
    EXPECT_LE(u, 0.8);
    if (u == -0.5) {
      EXPECT_GE(s.integral, previous_integral);
    }
    previous_integral = s.integral;
    plant.advance(u, kDt);
  }
  EXPECT_EQ(s.output, -0.5);
}

TEST(Pid, BumplessResetMakesTheNextOutputEqualTheGivenOne) {
  PidParams<double> p = loop_params();
  p.kd_s_per_kPa = 0.001;
  p.derivative_filter_s = 0.003;
  PidState<double> s;
  FirstOrderPlant plant;
  for (int k = 0; k < 300; ++k) plant.advance(pid_step(&s, p, 80.0, plant.pressure_kPa, kDt), kDt);

  pid_reset_to_output(&s, p, 0.37, 60.0, 55.0, 0.1);
  EXPECT_EQ(s.output, 0.37);
  for (double dt : {1e-4, 1e-3, 3.3e-3}) {
    PidState<double> copy = s;
    EXPECT_NEAR(pid_step(&copy, p, 60.0, 55.0, dt, 0.1), 0.37, 1e-12) << dt;
    // The following step moves only by the integral of the error over that step.
    EXPECT_NEAR(pid_step(&copy, p, 60.0, 55.0, dt, 0.1), 0.37 + 0.4 * 5.0 * dt, 1e-12) << dt;
  }
  // A requested output beyond the limits is clamped: the loop resumes at the limit.
  pid_reset_to_output(&s, p, 3.0, 60.0, 55.0);
  EXPECT_NEAR(pid_step(&s, p, 60.0, 55.0, kDt), 1.0, 1e-12);

  pid_reset(&s);
  EXPECT_EQ(s.integral, 0.0);
  EXPECT_EQ(s.output, 0.0);
  EXPECT_FALSE(s.has_previous);
}

TEST(Pid, NonFiniteInputsAreRefusedAndTheLastCommandHeld) {
  const PidParams<double> p = loop_params();
  PidState<double> s;
  PidState<double> twin;  // sees only the good samples
  const double held = pid_step(&s, p, 50.0, 40.0, kDt);
  pid_step(&twin, p, 50.0, 40.0, kDt);
  const PidState<double> before = s;

  struct Bad {
    double sp, y, dt, ff;
    PidStepStatus expected;
  };
  const Bad bad[] = {
      {50.0, kNaN, kDt, 0.0, PidStepStatus::kRejectedNonFiniteInput},
      {kNaN, 40.0, kDt, 0.0, PidStepStatus::kRejectedNonFiniteInput},
      {50.0, 40.0, kDt, kInf, PidStepStatus::kRejectedNonFiniteInput},
      {50.0, -kInf, kDt, 0.0, PidStepStatus::kRejectedNonFiniteInput},
      {50.0, 40.0, 0.0, 0.0, PidStepStatus::kRejectedBadTimeStep},
      {50.0, 40.0, -kDt, 0.0, PidStepStatus::kRejectedBadTimeStep},
      {50.0, 40.0, kNaN, 0.0, PidStepStatus::kRejectedBadTimeStep},
  };
  std::uint32_t n = 0;
  for (const Bad& b : bad) {
    EXPECT_EQ(pid_step(&s, p, b.sp, b.y, b.dt, b.ff), held);
    ++n;
    EXPECT_EQ(s.last_status, b.expected);
    EXPECT_EQ(s.rejected_samples, n);
    EXPECT_EQ(s.consecutive_rejections, n);
    EXPECT_EQ(s.integral, before.integral);
    EXPECT_EQ(s.derivative, before.derivative);
    EXPECT_EQ(s.previous_measured_kPa, before.previous_measured_kPa);
  }
  // Nothing was poisoned: the next good sample gives what a controller that never saw the bad ones gives.
  EXPECT_EQ(pid_step(&s, p, 50.0, 42.0, kDt), pid_step(&twin, p, 50.0, 42.0, kDt));
  EXPECT_EQ(s.last_status, PidStepStatus::kOk);
  EXPECT_EQ(s.consecutive_rejections, 0u);
  EXPECT_EQ(s.rejected_samples, n);
  EXPECT_TRUE(std::isfinite(s.integral));
  EXPECT_STRNE(to_string(PidStepStatus::kRejectedBadTimeStep), to_string(PidStepStatus::kOk));
}

TEST(Pid, FeedForwardAddsToTheCommandAndIsClamped) {
  PidParams<double> p;
  p.kp_per_kPa = 0.01;
  PidState<double> s;
  EXPECT_NEAR(pid_step(&s, p, 30.0, 20.0, kDt, 0.25), 0.1 + 0.25, 1e-15);
  EXPECT_EQ(pid_step(&s, p, 30.0, 20.0, kDt, 2.0), 1.0);
  EXPECT_EQ(pid_step(&s, p, 30.0, 20.0, kDt, -2.0), -1.0);
}

TEST(Pid, PressurePidKeepsItsParametersWhenGivenBadOnes) {
  PressurePid<float> pid;
  PidParams<float> good;
  good.kp_per_kPa = 0.05f;
  EXPECT_EQ(pid.configure(good), PidParamsStatus::kOk);
  PidParams<float> bad = good;
  bad.kp_per_kPa = -1.0f;
  EXPECT_EQ(pid.configure(bad), PidParamsStatus::kNegativeGain);
  EXPECT_EQ(pid.params().kp_per_kPa, 0.05f);
  EXPECT_FLOAT_EQ(pid.step(20.0f, 10.0f, 0.001f), 0.5f);
  EXPECT_EQ(pid.state().output, 0.5f);
  pid.reset_to_output(-0.2f, 20.0f, 10.0f);
  EXPECT_NEAR(pid.step(20.0f, 10.0f, 0.001f), -0.2f, 1e-6f);
  pid.reset();
  EXPECT_FALSE(pid.state().has_previous);
}

// step_without_filling caps the command at 0 (valve closed) for that step, venting stays possible, and the
// integral does not grow against the cap; a configured minimum above 0 still holds.
TEST(Pid, StepWithoutFillingClosesTheValveAndFreezesTheIntegral) {
  PressurePid<double> pid;
  PidParams<double> p;
  p.kp_per_kPa = 0.05;
  p.ki_per_kPa_s = 0.5;
  ASSERT_EQ(pid.configure(p), PidParamsStatus::kOk);
  EXPECT_DOUBLE_EQ(pid.step(60.0, 50.0, kDt), 0.5 + 0.0);  // K_p * 10 kPa, the integral starts at 0
  const double integral = pid.state().integral;
  EXPECT_GT(integral, 0.0);
  EXPECT_EQ(pid.step_without_filling(60.0, 50.0, kDt), 0.0);
  EXPECT_EQ(pid.state().integral, integral);  // pushing past the cap: frozen
  EXPECT_LT(pid.step_without_filling(40.0, 50.0, kDt), 0.0);  // venting is allowed
  PidParams<double> always_open = p;
  always_open.output_min = 0.2;
  ASSERT_EQ(pid.configure(always_open), PidParamsStatus::kOk);
  EXPECT_DOUBLE_EQ(pid.step_without_filling(60.0, 50.0, kDt), 0.2);
}

TEST(Pid, ChangingTheIntegralGainOnTheFlyDoesNotBumpTheCommand) {
  PidParams<double> p = loop_params();
  PressurePid<double> a, b;
  ASSERT_EQ(a.configure(p), PidParamsStatus::kOk);
  ASSERT_EQ(b.configure(p), PidParamsStatus::kOk);
  for (int k = 0; k < 50; ++k) {
    a.step(60.0, 40.0 + 0.2 * k, kDt);
    b.step(60.0, 40.0 + 0.2 * k, kDt);
  }
  p.ki_per_kPa_s *= 3.0;
  ASSERT_EQ(b.configure(p), PidParamsStatus::kOk);
  EXPECT_EQ(b.step(60.0, 50.0, kDt), a.step(60.0, 50.0, kDt));
  EXPECT_NE(b.step(60.0, 50.0, kDt), a.step(60.0, 50.0, kDt));  // from then on the new gain acts
}

}  // namespace
}  // namespace softjoint::control
