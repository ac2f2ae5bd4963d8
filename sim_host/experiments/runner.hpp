#pragma once
// Runs scenarios for the experiments: a fresh JointController configured from the experiment's controller
// configuration, a fresh plant from the plant file plus overrides, the lockstep loop of closed_loop, and the
// log slices the metrics need.

#include <cstdint>
#include <string>
#include <vector>

#include "lockstep.hpp"
#include "scenario.hpp"
#include "softjoint/joint/controller_config.hpp"

namespace softjoint::experiments {

struct RunContext {
  std::string out_dir;                      // this experiment's directory (created by the caller)
  uint64_t seed = 1;
  joint::ControllerConfig controller;       // tuned file + --set overrides
  std::string plant_file;                   // the plant parameter file
  std::vector<std::string> plant_overrides; // --plant-set, applied after each scenario's own overrides
  int csv_decimation = 1;                   // every n-th tick into the CSV logs
  double soak_hours = 1.0;                  // the soak's simulated hours (--hours)
};

// Runs `scenario` (its seed replaced by ctx.seed unless keep_seed) with `config`. False with a reason if the
// controller refuses the configuration, the plant parameters are invalid or the scenario is malformed.
bool run_scenario(const RunContext& ctx, const joint::ControllerConfig& config, closed_loop::Scenario scenario,
                  closed_loop::RunLog* log, std::string* error, bool keep_seed = false);

// Columns of a log between two times (inclusive), in internal units.
struct Series {
  std::vector<double> t_s;
  std::vector<double> goal_rad;
  std::vector<double> theta_rad;
};
Series series(const closed_loop::RunLog& log, double t_from_s, double t_to_s);

// Faults latched at any time during the run (OR of every row).
int faults_seen(const closed_loop::RunLog& log);

// Writes the log as CSV in ctx.out_dir/<file_name>.
bool write_csv(const RunContext& ctx, const closed_loop::RunLog& log, const std::string& file_name,
               std::string* error);

// Creates a directory and its parents. False with a reason.
bool make_directories(const std::string& path, std::string* error);

}  // namespace softjoint::experiments
