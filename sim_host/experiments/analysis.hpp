#pragma once
// Measurements on logged runs that the step metrics (sim_host/metrics) do not cover: the error after a step
// is reached, a sine fit for phase lag, averages over windows, peak deviation and recovery after a
// disturbance. Pure functions on vectors; angles in rad, times in s.

#include <cstddef>
#include <optional>
#include <vector>

#include "runner.hpp"

namespace softjoint::experiments {

// Figs. 7-8: the run is split where theta_goal changes; in each segment the step counts as reached at the
// first sample with |theta - goal| <= reach_band_rad, and the error from there to the segment's end is taken.
struct ReachResult {
  double max_error_rad = 0.0;       // over all reached segments (0 if none)
  std::size_t segments = 0;
  std::size_t not_reached = 0;      // segments that never came within the band
  std::vector<double> per_segment_max_error_rad;  // of the reached segments, in order
};
ReachResult error_after_reach(const Series& s, double reach_band_rad);

// Least-squares fit y = a sin(w t) + b cos(w t) + c at the known frequency: amplitude sqrt(a^2 + b^2) and the
// phase phi of y = A sin(w t + phi) + c. False if fewer than 3 samples or the fit is singular.
struct SineFit {
  double amplitude = 0.0;
  double phase_rad = 0.0;
  double offset = 0.0;
};
bool fit_sine(const std::vector<double>& t_s, const std::vector<double>& y, double frequency_Hz, SineFit* out);

// The mean of the plant's theta over [t_from_s, t_to_s]; nullopt if no sample.
std::optional<double> mean_theta(const closed_loop::RunLog& log, double t_from_s, double t_to_s);

// After an event at t_event_s: the largest |theta - reference_rad| up to t_to_s, and the recovery time: from the
// event to the last sample with |theta - reference_rad| > band_rad (0 if never outside; nullopt if still
// outside at t_to_s).
struct Deviation {
  double peak_rad = 0.0;
  std::optional<double> recovery_s;
};
Deviation deviation_after(const closed_loop::RunLog& log, double t_event_s, double t_to_s, double reference_rad,
                          double band_rad);

// The controller's angle estimate against the plant's true angle over [t_from_s, t_to_s] (radians).
struct EstimateError {
  double max_rad = 0.0;
  double rms_rad = 0.0;
  std::size_t samples = 0;
};
EstimateError estimate_error(const closed_loop::RunLog& log, double t_from_s, double t_to_s);

// Share of the samples in [t_from_s, t_to_s] in which either valve command is at its rail (|u| >= 0.999), in
// percent: a valve fully open one way or the other. nullopt if no sample.
std::optional<double> valve_saturated_pct(const closed_loop::RunLog& log, double t_from_s, double t_to_s);

// Peak to peak of the angle's content above cutoff_Hz over [t_from_s, t_to_s] (a 2nd-order Butterworth
// high-pass run forwards and backwards, so without phase shift; the first and last 0.2 s of the filtered
// window are left out as the filter's transient). Chatter shows here; a slow creep does not.
// nullopt if the window holds less than 0.5 s of samples.
std::optional<double> oscillation_pp_rad(const closed_loop::RunLog& log, double t_from_s, double t_to_s,
                                         double cutoff_Hz = 5.0);

}  // namespace softjoint::experiments
