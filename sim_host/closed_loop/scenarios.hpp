#pragma once
// The built-in scenarios of the paper's experiments (issue 4), shared by the experiment runner, the functional
// tests and the bus version. All start with add_standard_start() (arm at 50 ms, mode at 60 ms) and the first
// setpoint at 100 ms; references that vary continuously (P_S sines, angle sines) are streamed by the operator at
// 100 Hz, as a host would send them over the bus.
//
// Units: angles in rad, pressures in kPa gauge, times in s.

#include <cstdint>
#include <string>
#include <vector>

#include "scenario.hpp"

namespace softjoint::closed_loop {

inline constexpr double kPsi_kPa = 6.894757;
inline constexpr double kDeg_rad = 3.14159265358979323846 / 180.0;
inline constexpr double kOperatorStreamPeriod_s = 0.01;

// The paper's Table I sequence: hold goals[0] for initial_hold_s, then each further goal for hold_s.
// Default goals: -60, -30, 0, 30, 60, 30, 0, -30, -60 deg; 30 deg steps, 10 s each, 5 s to reach -60 first.
struct StepSequence {
  std::vector<double> goals_rad;
  double initial_hold_s = 5.0;
  double hold_s = 10.0;
  double stiffness_pressure_kPa = 10.0 * kPsi_kPa;
};
StepSequence table1_sequence();
// The time of the first step of the sequence (the end of the initial hold).
double first_step_time_s(const StepSequence& sequence);
Scenario step_sequence_scenario(const std::string& name, uint8_t mode, const StepSequence& sequence);

// Fig. 6: constant theta_goal while P_S = mean + amplitude sin(2 pi f t) from the first setpoint on.
Scenario stiffness_sine_scenario(const std::string& name, uint8_t mode, double theta_goal_rad, double mean_kPa,
                                 double amplitude_kPa, double frequency_Hz, double duration_s);

// Figs. 7, 8: theta_goal a square wave +/- amplitude_rad of frequency step_frequency_Hz (a step every half
// period, starting at +amplitude), P_S a sine as above.
Scenario square_steps_scenario(const std::string& name, uint8_t mode, double amplitude_rad, double step_frequency_Hz,
                               double mean_kPa, double ps_amplitude_kPa, double ps_frequency_Hz, double duration_s);

// Sinusoid tracking: theta_goal = amplitude sin(2 pi f (t - t0)) after settle_s at 0, P_S constant.
Scenario sine_tracking_scenario(const std::string& name, uint8_t mode, double amplitude_rad, double frequency_Hz,
                                double stiffness_pressure_kPa, double settle_s, double duration_s);

// By name: "table1", "fig6", "fig7", "fig8" (the paper's settings) and "steps_short" (0 -> 30 -> -30 deg,
// 3 s each, for tests). False for an unknown name.
bool builtin_scenario(const std::string& name, uint8_t mode, Scenario* out);
const std::vector<std::string>& builtin_scenario_names();

}  // namespace softjoint::closed_loop
