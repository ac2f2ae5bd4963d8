#pragma once
// One variant's entry of table1's summary.json (the schema of sim_host/experiments' run_table1: rise_s,
// settling_s, overshoot_pct with their standard deviations, counts and the per-step values), computed from a
// bus run's log with the same metrics and the same window (from the sample before the first step).
// TODO(experiments): run_table1 builds this object inline; once it exposes it, call that instead.

#include "json_writer.hpp"
#include "lockstep.hpp"

namespace softjoint::nodes {

experiments::JsonObject table1_variant_summary(const closed_loop::RunLog& log, double first_step_s);


}  // namespace softjoint::nodes
