#pragma once
// The soak (issue 13, soak.cpp): a long lockstep run of the plant and the JointNode the boards run, with random
// operator traffic (valid commands, garbage frames, floods, parameter writes while armed and disarmed, emergency
// stops, operator silences) and random plant faults with recoveries, all from one seed. Checked every tick and
// counted: no fault without a cause, no NaN, pressures within the limits, every frame accounted for, the node's
// and the controller's counters equal to the soak's own log of what it gave and got.

#include <cstdint>
#include <string>
#include <vector>

#include "runner.hpp"

namespace softjoint::experiments {

struct SoakEvent {
  double t_s = 0.0;
  std::string what;
};

struct SoakResult {
  uint64_t ticks = 0;
  double simulated_s = 0.0;
  // What the soak gave.
  uint64_t frames_given = 0;          // system-bus frames handed to the node
  uint64_t valid_commands = 0;        // well-formed operator commands for this node (heartbeats included)
  uint64_t garbage_frames = 0;        // random ids, lengths and bytes (never this node's emergency stop id)
  uint64_t flood_frames = 0;          // frames of the floods
  uint64_t floods = 0;
  uint64_t param_sets_armed = 0;
  uint64_t param_sets_disarmed = 0;
  uint64_t param_sets_disarmed_accepted = 0;
  uint64_t param_gets = 0;
  uint64_t emergency_stops = 0;
  uint64_t operator_silences = 0;
  uint64_t plant_faults = 0;
  uint64_t recoveries = 0;            // clear_faults accepted after a latch, joint re-armed
  // What the soak got and counted from the node's answers.
  uint64_t acks = 0;
  uint64_t acks_expected = 0;         // one per acknowledged command for this node, malformed ones included
  uint64_t param_responses = 0;
  uint64_t param_responses_expected = 0;
  uint64_t heartbeats = 0;
  uint64_t heartbeats_expected = 0;
  uint64_t telemetry_frames = 0;
  uint64_t version_replies = 0;
  uint64_t undecodable_tx = 0;        // frames the node sent that do not decode
  uint64_t telemetry_dropped_nan_measurement = 0;  // telemetry the node could not encode: a NaN sensor reading
  uint64_t mpc_ticks = 0;             // ticks whose outputs say an MPC solve ran
  // Outcomes of on_system_frame as the soak tallied them, against the node's counters.
  uint64_t outcome_accepted = 0, outcome_refused = 0, outcome_malformed = 0, outcome_unknown = 0,
           outcome_ignored = 0, outcome_wrong_bus = 0;
  uint64_t accepted_operator_commands = 0;  // accepted outcomes of the commands the node counts as such
  // Checks (all must be 0 / true).
  uint64_t latches = 0;               // fault latches seen
  uint64_t explained_latches = 0;     // each with a cause the soak made (stop, silence, plant fault)
  uint64_t unexpected_faults = 0;
  uint64_t nan_ticks = 0;             // a non-finite valve command or status value
  uint64_t valve_out_of_range = 0;    // a valve command outside [-1, 1]
  uint64_t unsafe_after_latch = 0;    // a valve command other than vent while latched (MPC trouble aside)
  uint64_t pressure_over_limit = 0;   // plant truth above over_pressure_limit_kPa, no plant fault on
  uint64_t desired_out_of_limits = 0; // a desired pressure outside the MPC limits while the loops drive
  uint64_t armed_param_set_accepted = 0;  // a parameter set while armed that was not refused
  uint64_t counter_mismatches = 0;    // node / controller counters that differ from the soak's log
  uint64_t refused_ticks = 0;         // the controller's refused ticks (no time fault is injected: must be 0)
  double peak_pressure_kPa = 0.0;     // plant truth, whole run
  double peak_pressure_no_fault_kPa = 0.0;
  double over_pressure_limit_kPa = 0.0;  // the supervisor's limit + 4 sd of the sensor's offset and noise
  std::vector<SoakEvent> unexpected;  // the first few, for the report
  std::vector<std::string> mismatches;
  bool pass() const;
};

// Runs `hours` of simulated time (seeded by ctx.seed). False (with a reason) only if the run could not be set up.
bool run_soak(const RunContext& ctx, double hours, SoakResult* result, std::string* error);

}  // namespace softjoint::experiments
