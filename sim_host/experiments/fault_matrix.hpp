#pragma once
// The fault matrix (issue 13, fault_matrix.cpp): every plant, bus and time fault injected alone into a closed-loop
// run through the JointNode; per fault whether it was detected and how many inner ticks after it became
// detectable the valves were in their safe state.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "runner.hpp"

namespace softjoint::experiments {

struct FaultRow {
  std::string name;
  bool supervised = false;        // some supervisor check watches this fault (else it runs, reported undetected)
  bool expect_detection = true;   // false: a disturbance, not a fault of the joint; it must not latch
  std::string detectable;         // what "detectable" means for it, or why nothing watches it
  bool detected = false;          // a fault latched after the injection
  std::optional<uint64_t> detectable_tick;
  std::optional<uint64_t> safe_tick;               // first tick latched with the valves vented
  std::optional<long long> ticks_to_safe_state;    // safe_tick - detectable_tick
  uint16_t first_faults = 0;      // the bits of the first latch (what detected it)
  uint16_t faults = 0;            // latched bits at the end (a vented joint goes on latching what it sees)
  bool unsafe_after_latch = false;  // a valve command other than the safe one after the latch
  double peak_pressure_kPa = 0.0;   // plant truth, after the injection
  double peak_abs_theta_rad = 0.0;
  double error_at_safe_rad = 0.0;   // |angle - goal| when the valves were made safe (how far it had gone)
  double end_error_rad = 0.0;       // |angle - goal| at the end of the run (plant truth)
  bool log_complete = false;        // a row per tick, every frame given counted by the node
};

// False (with a reason) if a run could not be set up, or a fault latched before the injection (a false alarm).
bool run_fault_matrix(const RunContext& ctx, std::vector<FaultRow>* rows, std::string* error);

}  // namespace softjoint::experiments
