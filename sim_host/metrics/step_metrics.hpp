#pragma once
// Step-response and error metrics for logged runs, with the definitions of PLANT.md (the paper's):
//   90 % rise time     first time |theta - theta_start| >= 0.9 |step|, measured from the step
//   5 % settling time  last time |theta - theta_goal| > 0.05 |step|, measured from the step
//   percent overshoot  largest excursion past theta_goal (in the step's direction) / |step| * 100, 0 if none
// where the step starts at the sample at which theta_goal changes, theta_start is the MEASURED angle at that
// sample and step = theta_goal - theta_start (so a step taken before the previous one settled is measured
// from where the joint really was). The rise condition is taken literally, with the absolute value: a
// response that first runs 90 % of the step the wrong way also meets it (the overshoot and settling numbers
// of such a run show what happened).
//
// Threshold crossings are located by linear interpolation between the two samples around them, so the times
// are not quantised to the log's sample period (a 1 kHz log would otherwise carry +-1 ms on every number).
// The overshoot is the largest sampled excursion.
//
// A metric that was never reached inside the step's window is reported as not reached (std::nullopt), never
// as a made-up number: no rise if |theta - theta_start| never got to 0.9 |step|; no settling if the last
// sample of the window is still outside the 5 % band (the window ended before the joint settled).
//
// Host-only (std::vector); angles in rad, times in s, any consistent unit works.

#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

namespace softjoint::metrics {

enum class MetricsStatus {
  kOk,
  kEmpty,              // no samples (or fewer than 2 where a step needs them)
  kLengthMismatch,     // time, goal and theta arrays differ in length
  kNonFinite,          // a NaN or infinite value in the inputs
  kTimeNotIncreasing,  // time must be strictly increasing
  kZeroStep,           // theta_goal equals theta_start: the step metrics are undefined
  kNoSamplesInWindow,  // the requested time window holds no sample
};

const char* to_string(MetricsStatus status);

struct StepMetrics {
  MetricsStatus status = MetricsStatus::kOk;
  std::size_t begin_index = 0;  // first sample of the step's window (the goal change), into the run's arrays
  std::size_t end_index = 0;    // one past the last sample of the window
  double step_time_s = 0.0;     // time of the goal change
  double window_s = 0.0;        // time from the step to the window's last sample
  double theta_start_rad = 0.0;
  double theta_goal_rad = 0.0;
  double step_rad = 0.0;                  // theta_goal - theta_start
  std::optional<double> rise_time_s;      // from the step; nullopt: 90 % never reached
  std::optional<double> settling_time_s;  // from the step; nullopt: not inside the 5 % band at the end
  double overshoot_pct = 0.0;
};

// One step: sample 0 is the goal change, the whole arrays are its window.
StepMetrics analyze_step(const std::vector<double>& time_s, const std::vector<double>& theta_rad,
                         double theta_goal_rad);

struct SplitOptions {
  // A change of theta_goal larger than this between consecutive samples starts a new step.
  double goal_change_tolerance_rad = 1e-9;
  // Also treat the run's first sample as a step (towards the first goal, from the measured start).
  bool first_segment_is_step = false;
};

struct RunAnalysis {
  MetricsStatus status = MetricsStatus::kOk;  // of the input arrays; each step also has its own status
  std::vector<StepMetrics> steps;
};

// Splits a logged run at the goal changes; each step's window runs to the sample before the next change (or
// the end of the log).
RunAnalysis analyze_run(const std::vector<double>& time_s, const std::vector<double>& theta_goal_rad,
                        const std::vector<double>& theta_rad, const SplitOptions& options = SplitOptions{});

// Mean and sample standard deviation (n - 1) over a set of values; nullopt when empty / fewer than 2.
std::optional<double> mean(const std::vector<double>& values);
std::optional<double> sample_stddev(const std::vector<double>& values);

// Over every step: a step whose metric was never reached enters the mean with its whole window (window_s), and
// is counted in not_reached, so that "count of count + not_reached reached" always stands beside the mean.
struct Statistic {
  std::size_t count = 0;         // steps whose metric was reached
  std::size_t not_reached = 0;   // steps whose metric was not reached (their window went into the mean)
  std::optional<double> mean;    // nullopt if there is no step
  std::optional<double> stddev;  // sample standard deviation; nullopt if fewer than 2 steps
};

struct RunSummary {
  std::size_t steps = 0;  // steps with status kOk; the others (zero steps) are left out entirely
  Statistic rise_time_s;
  Statistic settling_time_s;
  Statistic overshoot_pct;  // always reached: overshoot is 0 when there is none
};

// Mean and SD of each metric over the steps, as the paper's Table I reports them.
RunSummary summarize(const std::vector<StepMetrics>& steps);

inline constexpr double kForever = std::numeric_limits<double>::infinity();

struct ErrorResult {
  MetricsStatus status = MetricsStatus::kOk;
  double value_rad = 0.0;   // the error metric (same unit as theta)
  std::size_t samples = 0;  // samples inside the window
};

// Over the samples with t_from_s <= t <= t_to_s: max |theta - theta_goal|, and the RMS of theta - theta_goal
// (each sample weighted equally: meant for uniformly sampled logs).
ErrorResult max_abs_error(const std::vector<double>& time_s, const std::vector<double>& theta_goal_rad,
                          const std::vector<double>& theta_rad, double t_from_s = -kForever,
                          double t_to_s = kForever);
ErrorResult rms_error(const std::vector<double>& time_s, const std::vector<double>& theta_goal_rad,
                      const std::vector<double>& theta_rad, double t_from_s = -kForever,
                      double t_to_s = kForever);

}  // namespace softjoint::metrics
