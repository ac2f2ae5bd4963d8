#pragma once
// A scenario: what the operator and the world do to the joint, as a time-ordered list of events, plus the plant
// overrides and the seed. Pure data, deterministic: the same scenario, parameters and seed give the same run.
//
// Times are microseconds on the loop's clock (tick k runs at (k + 1) * 1000 us, lockstep.hpp). An event is
// applied in the first tick whose time is >= its time; events of the same time keep their list order.

#include <cstdint>
#include <string>
#include <vector>

#include "faults.hpp"

namespace softjoint::closed_loop {

enum class OperatorAction : uint8_t {
  kArm,
  kDisarm,
  kSetMode,           // mode
  kSetSetpoint,       // theta_goal_rad, stiffness_pressure_kPa
  kSetSetpointStiffness,  // theta_goal_rad, stiffness_Nm_per_rad (mapped to P_S by the controller's K(P_S))
  kDirectPressures,   // p_d0_kPa, p_d1_kPa
  kEmergencyStop,
  kResetFaults,
};

struct OperatorEvent {
  uint64_t at_us = 0;
  OperatorAction action = OperatorAction::kArm;
  uint8_t mode = 0;  // joint::ControlMode
  float theta_goal_rad = 0.0f;
  float stiffness_pressure_kPa = 0.0f;
  float stiffness_Nm_per_rad = 0.0f;
  float p_d0_kPa = 0.0f;
  float p_d1_kPa = 0.0f;
};

enum class PlantAction : uint8_t {
  kExternalTorque,  // set_external_torque_Nm(torque_Nm), held until the next such event
  kFault,           // add_fault(fault); the fault's own start and duration are absolute plant times
};

struct PlantEvent {
  uint64_t at_us = 0;
  PlantAction action = PlantAction::kExternalTorque;
  double torque_Nm = 0.0;
  sim::FaultEvent fault;
};

struct Scenario {
  std::string name;
  double duration_s = 0.0;
  std::vector<OperatorEvent> operator_events;  // sorted by at_us (stable)
  std::vector<PlantEvent> plant_events;        // sorted by at_us (stable)
  std::vector<std::string> plant_overrides;    // "key=value" on top of the plant parameter file
  uint64_t seed = 1;
  // Ticks by which the plant's sensor samples reach the controller late (a transport or processing latency
  // on top of the sensors' own delay); 0 = the newest sample every tick.
  uint32_t sensor_delay_ticks = 0;
  // Send operator_alive() every this many ticks (the operator is present); 0 = never.
  uint32_t heartbeat_period_ticks = 100;
};

// Builders that keep the lists sorted (stable for equal times).
void add_operator_event(Scenario* scenario, const OperatorEvent& event);
void add_plant_event(Scenario* scenario, const PlantEvent& event);

// Convenience constructors.
OperatorEvent arm_at(double t_s);
OperatorEvent mode_at(double t_s, uint8_t mode);
OperatorEvent setpoint_at(double t_s, double theta_goal_rad, double stiffness_pressure_kPa);
OperatorEvent setpoint_stiffness_at(double t_s, double theta_goal_rad, double stiffness_Nm_per_rad);
OperatorEvent direct_pressures_at(double t_s, double p_d0_kPa, double p_d1_kPa);
PlantEvent torque_at(double t_s, double torque_Nm);
PlantEvent fault_at(double t_s, const sim::FaultEvent& fault);

// Microseconds of a time in seconds, rounded to the nearest microsecond (t_s >= 0).
uint64_t to_us(double t_s);

// The standard start: arm at 50 ms (the sensors have reported by then) and enter `mode` at 60 ms.
void add_standard_start(Scenario* scenario, uint8_t mode);

// Checks ordering, finite values, event times within the duration. False with a reason.
bool validate_scenario(const Scenario& scenario, std::string* error);

}  // namespace softjoint::closed_loop
