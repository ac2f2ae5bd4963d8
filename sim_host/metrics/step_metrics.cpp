#include "step_metrics.hpp"

#include <algorithm>
#include <cmath>

namespace softjoint::metrics {
namespace {

bool all_finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

MetricsStatus check_time(const std::vector<double>& time_s) {
  if (time_s.empty()) return MetricsStatus::kEmpty;
  if (!all_finite(time_s)) return MetricsStatus::kNonFinite;
  for (std::size_t i = 1; i < time_s.size(); ++i) {
    if (!(time_s[i] > time_s[i - 1])) return MetricsStatus::kTimeNotIncreasing;
  }
  return MetricsStatus::kOk;
}

MetricsStatus check_run(const std::vector<double>& time_s, const std::vector<double>& goal,
                        const std::vector<double>& theta) {
  if (time_s.size() != goal.size() || time_s.size() != theta.size()) return MetricsStatus::kLengthMismatch;
  const MetricsStatus t = check_time(time_s);
  if (t != MetricsStatus::kOk) return t;
  if (!all_finite(goal) || !all_finite(theta)) return MetricsStatus::kNonFinite;
  return MetricsStatus::kOk;
}

// Time at which a quantity that is v0 at t0 and v1 at t1 passes `level`, by linear interpolation.
double crossing_time(double t0, double v0, double t1, double v1, double level) {
  if (v1 == v0) return t1;
  const double fraction = std::clamp((level - v0) / (v1 - v0), 0.0, 1.0);
  return t0 + fraction * (t1 - t0);
}

// The metrics of the samples [begin, end) of already validated arrays; `begin` is the goal change.
StepMetrics step_in_window(const std::vector<double>& t, const std::vector<double>& theta, double goal,
                           std::size_t begin, std::size_t end) {
  StepMetrics m;
  m.begin_index = begin;
  m.end_index = end;
  m.step_time_s = t[begin];
  m.window_s = t[end - 1] - t[begin];
  m.theta_start_rad = theta[begin];
  m.theta_goal_rad = goal;
  m.step_rad = goal - theta[begin];
  const double size = std::abs(m.step_rad);
  if (!(size > 0.0)) {
    m.status = MetricsStatus::kZeroStep;
    return m;
  }

  // 90 % rise: first sample with |theta - theta_start| >= 0.9 |step|, interpolated back to the crossing.
  const double rise_level = 0.9 * size;
  for (std::size_t i = begin + 1; i < end; ++i) {
    const double progress = std::abs(theta[i] - m.theta_start_rad);
    if (progress >= rise_level) {
      const double before = std::abs(theta[i - 1] - m.theta_start_rad);
      m.rise_time_s = crossing_time(t[i - 1], before, t[i], progress, rise_level) - m.step_time_s;
      break;
    }
  }

  // 5 % settling: the last sample outside the band; the joint left the band for good between it and the next.
  const double band = 0.05 * size;
  std::size_t last_outside = begin;  // the start itself is |step| > band away
  for (std::size_t i = end; i-- > begin;) {
    if (std::abs(theta[i] - goal) > band) {
      last_outside = i;
      break;
    }
  }
  if (last_outside + 1 < end) {
    const std::size_t j = last_outside;
    m.settling_time_s =
        crossing_time(t[j], std::abs(theta[j] - goal), t[j + 1], std::abs(theta[j + 1] - goal), band) -
        m.step_time_s;
  }

  // Overshoot: the largest excursion past the goal in the direction of the step.
  const double direction = m.step_rad > 0.0 ? 1.0 : -1.0;
  double excursion = 0.0;
  for (std::size_t i = begin; i < end; ++i) excursion = std::max(excursion, (theta[i] - goal) * direction);
  m.overshoot_pct = excursion / size * 100.0;
  return m;
}

Statistic statistic(const std::vector<double>& values, std::size_t not_reached) {
  Statistic s;
  s.count = values.size() - not_reached;
  s.not_reached = not_reached;
  s.mean = mean(values);
  s.stddev = sample_stddev(values);
  return s;
}

// Visits theta - goal for the samples inside [t_from, t_to]; returns the status and the count.
template <typename Visit>
ErrorResult visit_errors(const std::vector<double>& time_s, const std::vector<double>& goal,
                         const std::vector<double>& theta, double t_from_s, double t_to_s, Visit&& visit) {
  ErrorResult r;
  r.status = check_run(time_s, goal, theta);
  if (r.status != MetricsStatus::kOk) return r;
  for (std::size_t i = 0; i < time_s.size(); ++i) {
    if (time_s[i] < t_from_s || time_s[i] > t_to_s) continue;
    visit(theta[i] - goal[i]);
    ++r.samples;
  }
  if (r.samples == 0) r.status = MetricsStatus::kNoSamplesInWindow;
  return r;
}

}  // namespace

const char* to_string(MetricsStatus status) {
  switch (status) {
    case MetricsStatus::kOk:
      return "ok";
    case MetricsStatus::kEmpty:
      return "no samples";
    case MetricsStatus::kLengthMismatch:
      return "time, goal and theta arrays differ in length";
    case MetricsStatus::kNonFinite:
      return "an input value is NaN or infinite";
    case MetricsStatus::kTimeNotIncreasing:
      return "time must be strictly increasing";
    case MetricsStatus::kZeroStep:
      return "theta_goal equals the start angle: no step to measure";
    case MetricsStatus::kNoSamplesInWindow:
      return "no sample inside the requested time window";
  }
  return "unknown";
}

StepMetrics analyze_step(const std::vector<double>& time_s, const std::vector<double>& theta_rad,
                         double theta_goal_rad) {
  StepMetrics m;
  if (time_s.size() != theta_rad.size()) {
    m.status = MetricsStatus::kLengthMismatch;
    return m;
  }
  m.status = check_time(time_s);
  if (m.status == MetricsStatus::kOk && (!all_finite(theta_rad) || !std::isfinite(theta_goal_rad))) {
    m.status = MetricsStatus::kNonFinite;
  }
  if (m.status != MetricsStatus::kOk) return m;
  return step_in_window(time_s, theta_rad, theta_goal_rad, 0, time_s.size());
}

RunAnalysis analyze_run(const std::vector<double>& time_s, const std::vector<double>& theta_goal_rad,
                        const std::vector<double>& theta_rad, const SplitOptions& options) {
  RunAnalysis run;
  run.status = check_run(time_s, theta_goal_rad, theta_rad);
  if (run.status != MetricsStatus::kOk) return run;
  std::vector<std::size_t> starts;
  if (options.first_segment_is_step) starts.push_back(0);
  for (std::size_t i = 1; i < time_s.size(); ++i) {
    if (std::abs(theta_goal_rad[i] - theta_goal_rad[i - 1]) > options.goal_change_tolerance_rad) {
      starts.push_back(i);
    }
  }
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const std::size_t end = k + 1 < starts.size() ? starts[k + 1] : time_s.size();
    run.steps.push_back(step_in_window(time_s, theta_rad, theta_goal_rad[starts[k]], starts[k], end));
  }
  return run;
}

std::optional<double> mean(const std::vector<double>& values) {
  if (values.empty()) return std::nullopt;
  double sum = 0.0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

std::optional<double> sample_stddev(const std::vector<double>& values) {
  if (values.size() < 2) return std::nullopt;
  // Two passes: subtracting the mean first avoids the cancellation of sum(x^2) - n mean^2.
  const double m = *mean(values);
  double squares = 0.0;
  for (double v : values) squares += (v - m) * (v - m);
  return std::sqrt(squares / static_cast<double>(values.size() - 1));
}

RunSummary summarize(const std::vector<StepMetrics>& steps) {
  std::vector<double> rise, settling, overshoot;
  std::size_t no_rise = 0, no_settling = 0;
  RunSummary s;
  for (const StepMetrics& m : steps) {
    if (m.status != MetricsStatus::kOk) continue;
    ++s.steps;
    // A metric never reached counts as the step's whole window: leaving it out would make a controller that
    // never settles look better than one that settles late.
    rise.push_back(m.rise_time_s ? *m.rise_time_s : m.window_s);
    if (!m.rise_time_s) ++no_rise;
    settling.push_back(m.settling_time_s ? *m.settling_time_s : m.window_s);
    if (!m.settling_time_s) ++no_settling;
    overshoot.push_back(m.overshoot_pct);
  }
  s.rise_time_s = statistic(rise, no_rise);
  s.settling_time_s = statistic(settling, no_settling);
  s.overshoot_pct = statistic(overshoot, 0);
  return s;
}

ErrorResult max_abs_error(const std::vector<double>& time_s, const std::vector<double>& theta_goal_rad,
                          const std::vector<double>& theta_rad, double t_from_s, double t_to_s) {
  double largest = 0.0;
  ErrorResult r = visit_errors(time_s, theta_goal_rad, theta_rad, t_from_s, t_to_s,
                               [&](double e) { largest = std::max(largest, std::abs(e)); });
  if (r.status == MetricsStatus::kOk) r.value_rad = largest;
  return r;
}

ErrorResult rms_error(const std::vector<double>& time_s, const std::vector<double>& theta_goal_rad,
                      const std::vector<double>& theta_rad, double t_from_s, double t_to_s) {
  double squares = 0.0;
  ErrorResult r =
      visit_errors(time_s, theta_goal_rad, theta_rad, t_from_s, t_to_s, [&](double e) { squares += e * e; });
  if (r.status == MetricsStatus::kOk) r.value_rad = std::sqrt(squares / static_cast<double>(r.samples));
  return r;
}

}  // namespace softjoint::metrics
