#include "scenarios.hpp"

#include <cmath>

namespace softjoint::closed_loop {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFirstSetpoint_s = 0.1;

// P_S at time t of a sine that starts at the first setpoint.
double ps_sine(double t_s, double mean, double amplitude, double f_Hz) {
  return mean + amplitude * std::sin(2.0 * kPi * f_Hz * (t_s - kFirstSetpoint_s));
}

int stream_samples(double duration_s) {
  return static_cast<int>(std::floor((duration_s - kFirstSetpoint_s) / kOperatorStreamPeriod_s + 1e-9));
}

}  // namespace

StepSequence table1_sequence() {
  StepSequence s;
  for (double deg : {-60.0, -30.0, 0.0, 30.0, 60.0, 30.0, 0.0, -30.0, -60.0}) s.goals_rad.push_back(deg * kDeg_rad);
  return s;
}

double first_step_time_s(const StepSequence& sequence) { return kFirstSetpoint_s + sequence.initial_hold_s; }

Scenario step_sequence_scenario(const std::string& name, uint8_t mode, const StepSequence& seq) {
  Scenario s;
  s.name = name;
  add_standard_start(&s, mode);
  double t = kFirstSetpoint_s;
  for (std::size_t i = 0; i < seq.goals_rad.size(); ++i) {
    add_operator_event(&s, setpoint_at(t, seq.goals_rad[i], seq.stiffness_pressure_kPa));
    t += i == 0 ? seq.initial_hold_s : seq.hold_s;
  }
  s.duration_s = t;
  return s;
}

Scenario stiffness_sine_scenario(const std::string& name, uint8_t mode, double theta_goal_rad, double mean_kPa,
                                 double amplitude_kPa, double frequency_Hz, double duration_s) {
  Scenario s;
  s.name = name;
  s.duration_s = duration_s;
  add_standard_start(&s, mode);
  const int n = stream_samples(duration_s);
  for (int i = 0; i <= n; ++i) {
    const double t = kFirstSetpoint_s + i * kOperatorStreamPeriod_s;
    add_operator_event(&s, setpoint_at(t, theta_goal_rad, ps_sine(t, mean_kPa, amplitude_kPa, frequency_Hz)));
  }
  return s;
}

Scenario square_steps_scenario(const std::string& name, uint8_t mode, double amplitude_rad, double step_frequency_Hz,
                               double mean_kPa, double ps_amplitude_kPa, double ps_frequency_Hz, double duration_s) {
  Scenario s;
  s.name = name;
  s.duration_s = duration_s;
  add_standard_start(&s, mode);
  const double half_period_s = 0.5 / step_frequency_Hz;
  const int n = stream_samples(duration_s);
  for (int i = 0; i <= n; ++i) {
    const double t = kFirstSetpoint_s + i * kOperatorStreamPeriod_s;
    const long half = static_cast<long>(std::floor((t - kFirstSetpoint_s) / half_period_s + 1e-9));
    const double goal = half % 2 == 0 ? amplitude_rad : -amplitude_rad;
    add_operator_event(&s, setpoint_at(t, goal, ps_sine(t, mean_kPa, ps_amplitude_kPa, ps_frequency_Hz)));
  }
  return s;
}

Scenario sine_tracking_scenario(const std::string& name, uint8_t mode, double amplitude_rad, double frequency_Hz,
                                double stiffness_pressure_kPa, double settle_s, double duration_s) {
  Scenario s;
  s.name = name;
  s.duration_s = duration_s;
  add_standard_start(&s, mode);
  const int n = stream_samples(duration_s);
  const double t0 = kFirstSetpoint_s + settle_s;
  for (int i = 0; i <= n; ++i) {
    const double t = kFirstSetpoint_s + i * kOperatorStreamPeriod_s;
    const double goal = t < t0 ? 0.0 : amplitude_rad * std::sin(2.0 * kPi * frequency_Hz * (t - t0));
    add_operator_event(&s, setpoint_at(t, goal, stiffness_pressure_kPa));
  }
  return s;
}

const std::vector<std::string>& builtin_scenario_names() {
  static const std::vector<std::string> names = {"table1", "fig6", "fig7", "fig8", "steps_short"};
  return names;
}

bool builtin_scenario(const std::string& name, uint8_t mode, Scenario* out) {
  const double ps = 10.0 * kPsi_kPa;
  if (name == "table1") {
    *out = step_sequence_scenario(name, mode, table1_sequence());
  } else if (name == "fig6") {
    *out = stiffness_sine_scenario(name, mode, 0.0, ps, 5.0 * kPsi_kPa, 0.2, 25.0);
  } else if (name == "fig7") {
    *out = square_steps_scenario(name, mode, 30.0 * kDeg_rad, 0.2, ps, 2.5 * kPsi_kPa, 0.13, 30.1);
  } else if (name == "fig8") {
    *out = square_steps_scenario(name, mode, 30.0 * kDeg_rad, 0.13, ps, 2.5 * kPsi_kPa, 0.2, 30.9);
  } else if (name == "steps_short") {
    StepSequence seq;
    seq.goals_rad = {0.0, 30.0 * kDeg_rad, -30.0 * kDeg_rad};
    seq.initial_hold_s = 2.0;
    seq.hold_s = 3.0;
    *out = step_sequence_scenario(name, mode, seq);
  } else {
    return false;
  }
  return true;
}

}  // namespace softjoint::closed_loop
