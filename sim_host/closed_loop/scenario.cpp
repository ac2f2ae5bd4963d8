#include "scenario.hpp"

#include <algorithm>
#include <cmath>

#include "softjoint/joint/joint_state.hpp"

namespace softjoint::closed_loop {

uint64_t to_us(double t_s) { return t_s <= 0.0 ? 0u : static_cast<uint64_t>(std::llround(t_s * 1e6)); }

void add_operator_event(Scenario* s, const OperatorEvent& e) {
  // upper_bound keeps events of the same time in insertion order.
  const auto pos = std::upper_bound(s->operator_events.begin(), s->operator_events.end(), e.at_us,
                                    [](uint64_t t, const OperatorEvent& o) { return t < o.at_us; });
  s->operator_events.insert(pos, e);
}

void add_plant_event(Scenario* s, const PlantEvent& e) {
  const auto pos = std::upper_bound(s->plant_events.begin(), s->plant_events.end(), e.at_us,
                                    [](uint64_t t, const PlantEvent& p) { return t < p.at_us; });
  s->plant_events.insert(pos, e);
}

OperatorEvent arm_at(double t_s) {
  OperatorEvent e;
  e.at_us = to_us(t_s);
  e.action = OperatorAction::kArm;
  return e;
}

OperatorEvent mode_at(double t_s, uint8_t mode) {
  OperatorEvent e;
  e.at_us = to_us(t_s);
  e.action = OperatorAction::kSetMode;
  e.mode = mode;
  return e;
}

OperatorEvent setpoint_at(double t_s, double theta_goal_rad, double stiffness_pressure_kPa) {
  OperatorEvent e;
  e.at_us = to_us(t_s);
  e.action = OperatorAction::kSetSetpoint;
  e.theta_goal_rad = static_cast<float>(theta_goal_rad);
  e.stiffness_pressure_kPa = static_cast<float>(stiffness_pressure_kPa);
  return e;
}

OperatorEvent setpoint_stiffness_at(double t_s, double theta_goal_rad, double stiffness_Nm_per_rad) {
  OperatorEvent e;
  e.at_us = to_us(t_s);
  e.action = OperatorAction::kSetSetpointStiffness;
  e.theta_goal_rad = static_cast<float>(theta_goal_rad);
  e.stiffness_Nm_per_rad = static_cast<float>(stiffness_Nm_per_rad);
  return e;
}

OperatorEvent direct_pressures_at(double t_s, double p_d0_kPa, double p_d1_kPa) {
  OperatorEvent e;
  e.at_us = to_us(t_s);
  e.action = OperatorAction::kDirectPressures;
  e.p_d0_kPa = static_cast<float>(p_d0_kPa);
  e.p_d1_kPa = static_cast<float>(p_d1_kPa);
  return e;
}

PlantEvent torque_at(double t_s, double torque_Nm) {
  PlantEvent e;
  e.at_us = to_us(t_s);
  e.action = PlantAction::kExternalTorque;
  e.torque_Nm = torque_Nm;
  return e;
}

PlantEvent fault_at(double t_s, const sim::FaultEvent& fault) {
  PlantEvent e;
  e.at_us = to_us(t_s);
  e.action = PlantAction::kFault;
  e.fault = fault;
  return e;
}

void add_standard_start(Scenario* s, uint8_t mode) {
  add_operator_event(s, arm_at(0.05));
  add_operator_event(s, mode_at(0.06, mode));
}

bool validate_scenario(const Scenario& s, std::string* error) {
  if (!(s.duration_s > 0.0) || !std::isfinite(s.duration_s)) {
    *error = "duration must be a positive number of seconds";
    return false;
  }
  const uint64_t end_us = to_us(s.duration_s);
  uint64_t last = 0;
  for (std::size_t i = 0; i < s.operator_events.size(); ++i) {
    const OperatorEvent& e = s.operator_events[i];
    if (e.at_us < last) {
      *error = "operator event " + std::to_string(i) + " is out of time order";
      return false;
    }
    last = e.at_us;
    if (e.at_us > end_us) {
      *error = "operator event " + std::to_string(i) + " lies after the end of the scenario";
      return false;
    }
    if (!std::isfinite(e.theta_goal_rad) || !std::isfinite(e.stiffness_pressure_kPa) || !std::isfinite(e.p_d0_kPa) ||
        !std::isfinite(e.p_d1_kPa)) {
      *error = "operator event " + std::to_string(i) + " has a non-finite value";
      return false;
    }
    if (e.action == OperatorAction::kSetMode && e.mode >= joint::kControlModeCount) {
      *error = "operator event " + std::to_string(i) + " names mode " + std::to_string(e.mode);
      return false;
    }
  }
  last = 0;
  for (std::size_t i = 0; i < s.plant_events.size(); ++i) {
    const PlantEvent& e = s.plant_events[i];
    if (e.at_us < last) {
      *error = "plant event " + std::to_string(i) + " is out of time order";
      return false;
    }
    last = e.at_us;
    if (e.at_us > end_us) {
      *error = "plant event " + std::to_string(i) + " lies after the end of the scenario";
      return false;
    }
    if (e.action == PlantAction::kExternalTorque && !std::isfinite(e.torque_Nm)) {
      *error = "plant event " + std::to_string(i) + " has a non-finite torque";
      return false;
    }
    std::string reason;
    if (e.action == PlantAction::kFault && !sim::validate_fault(e.fault, &reason)) {
      *error = "plant event " + std::to_string(i) + ": " + reason;
      return false;
    }
  }
  return true;
}

}  // namespace softjoint::closed_loop
