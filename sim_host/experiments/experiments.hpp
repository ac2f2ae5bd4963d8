#pragma once
// The experiments of issue 4: each runs its scenarios, writes CSV logs into ctx.out_dir and fills the summary
// (written as summary.json by the caller). Plots are drawn afterwards by tools/plots/plot_experiment.py.

#include <string>
#include <vector>

#include "json_writer.hpp"
#include "runner.hpp"

namespace softjoint::experiments {

using ExperimentFn = bool (*)(const RunContext& ctx, JsonObject* summary, std::string* error);

struct Experiment {
  const char* name;
  const char* description;
  ExperimentFn run;
};

const std::vector<Experiment>& experiments();
const Experiment* find_experiment(const std::string& name);

bool run_table1(const RunContext& ctx, JsonObject* summary, std::string* error);
bool run_fig6(const RunContext& ctx, JsonObject* summary, std::string* error);
bool run_fig7(const RunContext& ctx, JsonObject* summary, std::string* error);
bool run_fig8(const RunContext& ctx, JsonObject* summary, std::string* error);
bool run_stiffness(const RunContext& ctx, JsonObject* summary, std::string* error);
bool run_disturbance(const RunContext& ctx, JsonObject* summary, std::string* error);
bool run_tracking(const RunContext& ctx, JsonObject* summary, std::string* error);
bool run_montecarlo(const RunContext& ctx, JsonObject* summary, std::string* error);
bool run_faults(const RunContext& ctx, JsonObject* summary, std::string* error);  // fault_matrix.cpp
bool run_soak_experiment(const RunContext& ctx, JsonObject* summary, std::string* error);  // soak.cpp

}  // namespace softjoint::experiments
