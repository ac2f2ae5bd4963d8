// softjoint_bus_finish: makes a lockstep bus run's outputs natively from what the two nodes left behind -- the
// plant node's raw log (softjoint_plant_node --raw-log) and the controller node's trace: it merges the trace
// into the log and writes OUT/<scenario>_<variant>.csv, the exact log and, for step scenarios, the table1
// summary JSON, exactly as the plant node does itself without --raw-log (the demo defers this step out of the
// emulated VM, where it takes seconds).

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "controller_trace.hpp"
#include "exact_log.hpp"
#include "run_log_file.hpp"
#include "runner.hpp"
#include "scenarios.hpp"
#include "table1_summary.hpp"

using namespace softjoint;

int main(int argc, char** argv) {
  std::string raw, trace_path, out_dir = ".", variant, exact_log;
  int csv_decimation = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has = i + 1 < argc;
    if (a == "--raw-log" && has) raw = argv[++i];
    else if (a == "--controller-trace" && has) trace_path = argv[++i];
    else if (a == "--out" && has) out_dir = argv[++i];
    else if (a == "--variant" && has) variant = argv[++i];
    else if (a == "--exact-log" && has) exact_log = argv[++i];
    else if (a == "--csv-decimation" && has) csv_decimation = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr,
                   "usage: softjoint_bus_finish --raw-log FILE --variant NAME [--controller-trace FILE] [--out DIR]\n"
                   "  [--exact-log FILE] [--csv-decimation N]\n");
      return 2;
    }
  }
  if (raw.empty() || variant.empty() || csv_decimation < 1) {
    std::fprintf(stderr, "softjoint_bus_finish: --raw-log and --variant are required, --csv-decimation >= 1\n");
    return 2;
  }
  std::string error;
  closed_loop::RunLog log;
  if (!nodes::read_run_log(raw, &log, &error)) {
    std::fprintf(stderr, "softjoint_bus_finish: %s\n", error.c_str());
    return 1;
  }
  if (!trace_path.empty()) {
    nodes::Trace trace;
    if (!nodes::read_trace(trace_path, &trace, &error) || !nodes::merge_trace(trace, &log, &error)) {
      std::fprintf(stderr, "softjoint_bus_finish: %s\n", error.c_str());
      return 1;
    }
  }
  if (!experiments::make_directories(out_dir, &error)) {
    std::fprintf(stderr, "softjoint_bus_finish: %s\n", error.c_str());
    return 1;
  }
  const std::string base = out_dir + "/" + log.scenario + "_" + variant;
  if (!closed_loop::write_log_csv(log, base + ".csv", csv_decimation, &error) ||
      (!exact_log.empty() && !nodes::write_exact_log(log, exact_log, &error))) {
    std::fprintf(stderr, "softjoint_bus_finish: %s\n", error.c_str());
    return 1;
  }
  if (log.scenario == "table1" || log.scenario == "steps_short") {
    double first_step_s = closed_loop::first_step_time_s(closed_loop::table1_sequence());
    if (log.scenario == "steps_short") first_step_s = 2.0;  // builtin_scenario: initial hold 2 s
    std::ofstream json(base + ".json");
    json << nodes::table1_variant_summary(log, first_step_s).dump() << "\n";
    if (!json) {
      std::fprintf(stderr, "softjoint_bus_finish: cannot write %s.json\n", base.c_str());
      return 1;
    }
  }
  return 0;
}
