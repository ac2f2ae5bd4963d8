#include "step_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

namespace softjoint::metrics {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Log {
  std::vector<double> t, goal, theta;
};

// Samples f(t) at t = t0 + k dt, k = 0..n-1.
Log sample(const std::function<double(double)>& f, double goal, double dt, int n, double t0 = 0.0) {
  Log log;
  for (int k = 0; k < n; ++k) {
    const double t = t0 + k * dt;
    log.t.push_back(t);
    log.goal.push_back(goal);
    log.theta.push_back(f(t));
  }
  return log;
}

// First-order response from `start` to `goal` with time constant tau.
std::function<double(double)> first_order(double start, double goal, double tau) {
  return [=](double t) { return goal + (start - goal) * std::exp(-t / tau); };
}

// Unit-step response of wn^2 / (s^2 + 2 zeta wn s + wn^2), scaled to go from start to goal.
std::function<double(double)> second_order(double start, double goal, double zeta, double wn) {
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  const double phi = std::acos(zeta);
  return [=](double t) {
    const double unit =
        1.0 - std::exp(-zeta * wn * t) / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t + phi);
    return start + (goal - start) * unit;
  };
}

// Root of g on [a, b] (g(a), g(b) of opposite sign) by bisection to machine precision.
double bisect(const std::function<double(double)>& g, double a, double b) {
  const bool rising = g(a) < 0.0;
  for (int i = 0; i < 200 && b - a > 1e-15; ++i) {
    const double m = 0.5 * (a + b);
    ((g(m) < 0.0) == rising ? a : b) = m;
  }
  return 0.5 * (a + b);
}

TEST(StepMetrics, FirstOrderRiseIsTauLnTenAndSettlingTauLnTwenty) {
  const double tau = 0.3;
  for (const auto& [start, goal] : {std::pair{0.0, 1.0}, std::pair{0.3, -0.5}}) {
    const Log log = sample(first_order(start, goal, tau), goal, 1e-3, 3001);
    const StepMetrics m = analyze_step(log.t, log.theta, goal);
    ASSERT_EQ(m.status, MetricsStatus::kOk);
    ASSERT_TRUE(m.rise_time_s.has_value());
    ASSERT_TRUE(m.settling_time_s.has_value());
    // Interpolated crossings: the error is O(dt^2 / tau), far below the 1 ms a sample-quantised answer has.
    EXPECT_NEAR(*m.rise_time_s, tau * std::log(10.0), 1e-6);
    EXPECT_NEAR(*m.settling_time_s, tau * std::log(20.0), 1e-6);
    EXPECT_EQ(m.overshoot_pct, 0.0);
    EXPECT_DOUBLE_EQ(m.step_rad, goal - start);
    EXPECT_DOUBLE_EQ(m.theta_start_rad, start);
    EXPECT_DOUBLE_EQ(m.window_s, 3.0);
  }
}

TEST(StepMetrics, IrregularSamplingStillFindsTheCrossings) {
  const double tau = 0.2;
  const auto f = first_order(0.0, 0.5, tau);
  Log log;
  double t = 0.0;
  for (int k = 0; k < 4000; ++k) {
    log.t.push_back(t);
    log.theta.push_back(f(t));
    t += (k % 3 == 0) ? 0.4e-3 : 0.9e-3;  // jittered sample period
  }
  const StepMetrics m = analyze_step(log.t, log.theta, 0.5);
  EXPECT_NEAR(*m.rise_time_s, tau * std::log(10.0), 2e-6);
  EXPECT_NEAR(*m.settling_time_s, tau * std::log(20.0), 2e-6);
}

TEST(StepMetrics, SecondOrderUnderdampedOvershootRiseAndSettling) {
  const double wn = 2.0 * kPi * 1.5;
  for (double zeta : {0.2, 0.45, 0.7}) {
    const double start = 0.2, goal = -0.3;  // a negative step: signs must not matter
    const auto f = second_order(start, goal, zeta, wn);
    const Log log = sample(f, goal, 1e-4, 40001);
    const StepMetrics m = analyze_step(log.t, log.theta, goal);
    ASSERT_EQ(m.status, MetricsStatus::kOk);
    EXPECT_NEAR(m.overshoot_pct, 100.0 * std::exp(-zeta * kPi / std::sqrt(1.0 - zeta * zeta)), 1e-4) << zeta;

    // Independent references from the closed form: the 90 % crossing lies before the first peak
    // t_p = pi / wd, where the response is monotonic.
    const double tp = kPi / (wn * std::sqrt(1.0 - zeta * zeta));
    const double step = std::abs(goal - start);
    const double rise = bisect([&](double t) { return std::abs(f(t) - start) - 0.9 * step; }, 0.0, tp);
    EXPECT_NEAR(*m.rise_time_s, rise, 1e-6) << zeta;
    // Settling: scan the closed form backwards for the last time it is outside the 5 % band, then bisect.
    const auto outside = [&](double t) { return std::abs(f(t) - goal) - 0.05 * step; };
    double t_hi = 4.0;
    while (outside(t_hi) <= 0.0) t_hi -= 1e-4;
    const double settle = bisect(outside, t_hi, t_hi + 1e-4);
    EXPECT_NEAR(*m.settling_time_s, settle, 1e-6) << zeta;
  }
}

TEST(StepMetrics, NeverRisingIsReportedAsNotReached) {
  // Stalls at 80 % of the step: no 90 % rise, never inside the 5 % band.
  const Log log = sample(first_order(0.0, 0.8, 0.1), 1.0, 1e-3, 2000);
  const StepMetrics m = analyze_step(log.t, log.theta, 1.0);
  EXPECT_EQ(m.status, MetricsStatus::kOk);
  EXPECT_FALSE(m.rise_time_s.has_value());
  EXPECT_FALSE(m.settling_time_s.has_value());
  EXPECT_EQ(m.overshoot_pct, 0.0);
}

TEST(StepMetrics, StillOscillatingAtTheEndIsNotSettled) {
  const double goal = 1.0;
  const Log log = sample(second_order(0.0, goal, 0.02, 2.0 * kPi), goal, 1e-3, 3000);
  const StepMetrics m = analyze_step(log.t, log.theta, goal);
  ASSERT_TRUE(m.rise_time_s.has_value());
  EXPECT_FALSE(m.settling_time_s.has_value());
  EXPECT_GT(m.overshoot_pct, 90.0);
}

TEST(StepMetrics, ZeroStepAndBadInputsReturnAStatus) {
  EXPECT_EQ(analyze_step({0.0, 1.0}, {0.5, 0.5}, 0.5).status, MetricsStatus::kZeroStep);
  EXPECT_EQ(analyze_step({}, {}, 1.0).status, MetricsStatus::kEmpty);
  EXPECT_EQ(analyze_step({0.0, 1.0}, {0.0}, 1.0).status, MetricsStatus::kLengthMismatch);
  EXPECT_EQ(analyze_step({0.0, 0.0}, {0.0, 1.0}, 1.0).status, MetricsStatus::kTimeNotIncreasing);
  EXPECT_EQ(analyze_step({0.0, 1.0}, {0.0, std::nan("")}, 1.0).status, MetricsStatus::kNonFinite);
  EXPECT_EQ(analyze_step({0.0, 1.0}, {0.0, 1.0}, std::numeric_limits<double>::infinity()).status,
            MetricsStatus::kNonFinite);
  const std::vector<double> t{0.0, 1.0}, g{0.0, 0.0}, y{0.0, 0.0};
  EXPECT_EQ(analyze_run(t, g, {0.0}).status, MetricsStatus::kLengthMismatch);
  EXPECT_EQ(analyze_run({1.0, 0.5}, g, y).status, MetricsStatus::kTimeNotIncreasing);
  EXPECT_EQ(analyze_run(t, {0.0, std::nan("")}, y).status, MetricsStatus::kNonFinite);
  EXPECT_STRNE(to_string(MetricsStatus::kZeroStep), to_string(MetricsStatus::kOk));
}

// A run of goal changes, each answered by a first-order response from wherever the joint was at the change
// (not yet settled after the short third segment): every step's rise is still exactly tau ln 10.
TEST(StepMetrics, RunIsSplitAtGoalChanges) {
  const double tau = 0.1, dt = 1e-3;
  // A chord across one sample of exp(-t/tau) misplaces a level crossing by at most dt^2 / (8 tau).
  const double interpolation_tol = dt * dt / (4.0 * tau);
  const double goals[] = {0.0, 0.5236, -0.5236, 0.0, 1.0472};
  const double durations[] = {1.0, 3.0, 3.0, 0.25, 3.0};
  Log log;
  double theta = 0.1, t = 0.0;
  for (int s = 0; s < 5; ++s) {
    const auto f = first_order(theta, goals[s], tau);
    const int n = static_cast<int>(std::lround(durations[s] / dt));
    for (int k = 0; k < n; ++k) {
      log.t.push_back(t);
      log.goal.push_back(goals[s]);
      log.theta.push_back(f(k * dt));
      t += dt;
    }
    theta = f(n * dt);
  }
  const RunAnalysis run = analyze_run(log.t, log.goal, log.theta);
  ASSERT_EQ(run.status, MetricsStatus::kOk);
  ASSERT_EQ(run.steps.size(), 4u);
  const double step_times[] = {1.0, 4.0, 7.0, 7.25};
  for (std::size_t i = 0; i < 4; ++i) {
    const StepMetrics& m = run.steps[i];
    EXPECT_EQ(m.status, MetricsStatus::kOk);
    EXPECT_NEAR(m.step_time_s, step_times[i], 1e-9);
    EXPECT_EQ(m.theta_goal_rad, goals[i + 1]);
    EXPECT_EQ(m.theta_start_rad, log.theta[m.begin_index]);
    EXPECT_EQ(m.end_index, i + 1 < 4 ? run.steps[i + 1].begin_index : log.t.size());
    ASSERT_TRUE(m.rise_time_s.has_value()) << i;
    EXPECT_NEAR(*m.rise_time_s, tau * std::log(10.0), interpolation_tol) << i;
  }
  // The 0.25 s segment ends before tau ln 20 = 0.30 s: not settled. The others settle at tau ln 20.
  EXPECT_FALSE(run.steps[2].settling_time_s.has_value());
  EXPECT_NEAR(*run.steps[0].settling_time_s, tau * std::log(20.0), interpolation_tol);
  EXPECT_NEAR(*run.steps[3].settling_time_s, tau * std::log(20.0), interpolation_tol);

  SplitOptions first;
  first.first_segment_is_step = true;
  const RunAnalysis with_first = analyze_run(log.t, log.goal, log.theta, first);
  ASSERT_EQ(with_first.steps.size(), 5u);
  EXPECT_EQ(with_first.steps[0].begin_index, 0u);
  EXPECT_DOUBLE_EQ(with_first.steps[0].step_rad, -0.1);

  const RunSummary summary = summarize(run.steps);
  EXPECT_EQ(summary.steps, 4u);
  EXPECT_EQ(summary.rise_time_s.count, 4u);
  EXPECT_NEAR(*summary.rise_time_s.mean, tau * std::log(10.0), 1e-6);
  EXPECT_NEAR(*summary.rise_time_s.stddev, 0.0, 1e-6);
  EXPECT_EQ(summary.settling_time_s.count, 3u);
  EXPECT_EQ(summary.settling_time_s.not_reached, 1u);
  EXPECT_EQ(*summary.overshoot_pct.mean, 0.0);
}

TEST(StepMetrics, MeanAndSampleStandardDeviation) {
  const std::vector<double> v{2, 4, 4, 4, 5, 5, 7, 9};
  EXPECT_DOUBLE_EQ(*mean(v), 5.0);
  EXPECT_DOUBLE_EQ(*sample_stddev(v), std::sqrt(32.0 / 7.0));  // n - 1, not the population SD of 2
  EXPECT_FALSE(mean({}).has_value());
  EXPECT_FALSE(sample_stddev({3.0}).has_value());
  // Large offset: the two-pass form keeps full precision.
  EXPECT_NEAR(*sample_stddev({1e9 + 1.0, 1e9 + 2.0, 1e9 + 3.0}), 1.0, 1e-9);
}

TEST(StepMetrics, SummaryLeavesOutZeroStepsAndCountsMissingMetricsAsTheirWindow) {
  StepMetrics a, b, c, zero;
  a.window_s = b.window_s = c.window_s = 10.0;
  a.rise_time_s = 0.5;
  a.settling_time_s = 1.2;
  a.overshoot_pct = 2.0;
  b.rise_time_s = 0.7;
  b.settling_time_s = 1.6;
  b.overshoot_pct = 4.0;
  c.overshoot_pct = 0.0;  // never rose, never settled
  zero.status = MetricsStatus::kZeroStep;
  zero.rise_time_s = 100.0;
  const RunSummary s = summarize({a, b, c, zero});
  EXPECT_EQ(s.steps, 3u);
  EXPECT_EQ(s.rise_time_s.count, 2u);
  EXPECT_EQ(s.rise_time_s.not_reached, 1u);
  // The step that never rose counts as its 10 s window: (0.5 + 0.7 + 10) / 3.
  EXPECT_DOUBLE_EQ(*s.rise_time_s.mean, (0.5 + 0.7 + 10.0) / 3.0);
  EXPECT_DOUBLE_EQ(*s.settling_time_s.mean, (1.2 + 1.6 + 10.0) / 3.0);
  EXPECT_EQ(s.settling_time_s.not_reached, 1u);
  EXPECT_EQ(s.overshoot_pct.count, 3u);
  EXPECT_EQ(s.overshoot_pct.not_reached, 0u);
  EXPECT_DOUBLE_EQ(*s.overshoot_pct.mean, 2.0);
  // One step that never rose: the mean is its window, never a missing value read as zero.
  const RunSummary one = summarize({c});
  EXPECT_DOUBLE_EQ(*one.rise_time_s.mean, 10.0);
  EXPECT_EQ(one.rise_time_s.count, 0u);
  EXPECT_FALSE(one.rise_time_s.stddev.has_value());
  const RunSummary none = summarize({zero});
  EXPECT_FALSE(none.rise_time_s.mean.has_value());
}

TEST(StepMetrics, MaxAbsAndRmsErrorOverAWindow) {
  // Error 0.5 before t = 1 s, then a sine of amplitude 0.02 rad over whole periods, sampled at 1 kHz.
  Log log;
  for (int k = 0; k < 3000; ++k) {
    const double t = k / 1000.0;  // exactly 1.0 at k = 1000
    log.t.push_back(t);
    log.goal.push_back(0.3);
    log.theta.push_back(t < 1.0 ? 0.8 : 0.3 + 0.02 * std::sin(2.0 * kPi * 5.0 * (t - 1.0)));
  }
  const ErrorResult all = max_abs_error(log.t, log.goal, log.theta);
  EXPECT_EQ(all.status, MetricsStatus::kOk);
  EXPECT_NEAR(all.value_rad, 0.5, 1e-15);
  EXPECT_EQ(all.samples, 3000u);
  const ErrorResult after = max_abs_error(log.t, log.goal, log.theta, 1.0);
  EXPECT_NEAR(after.value_rad, 0.02, 1e-12);  // 1 kHz samples hit the 5 Hz sine's peaks
  EXPECT_LE(after.value_rad, 0.02 + 1e-15);
  EXPECT_EQ(after.samples, 2000u);
  // 2000 uniform samples over 10 whole periods: the mean of sin^2 is exactly 1/2.
  const ErrorResult rms = rms_error(log.t, log.goal, log.theta, 1.0, 2.9995);
  EXPECT_EQ(rms.samples, 2000u);
  EXPECT_NEAR(rms.value_rad, 0.02 / std::sqrt(2.0), 1e-12);
  EXPECT_EQ(rms_error(log.t, log.goal, log.theta, 5.0).status, MetricsStatus::kNoSamplesInWindow);
  EXPECT_EQ(max_abs_error(log.t, {0.0}, log.theta).status, MetricsStatus::kLengthMismatch);
}

}  // namespace
}  // namespace softjoint::metrics
