// softjoint_bus_compare: runs a scenario in process (closed_loop::run_lockstep with a JointController, as
// sim_host/experiments does) and compares its exact log with a bus run's (softjoint_plant_node --exact-log).
// By default the scenario's setpoints are first rounded as the bus rounds them (operator_frames.hpp), which is
// the reference the bus run must equal bit for bit; --raw compares against the unrounded scenario instead.
// --no-run compares an --out file of an earlier run (the demo runs the references while the bus run goes on).
// Exit 0 when identical (or with --raw, when it ran), 1 when they differ.

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "controller_config_file.hpp"
#include "exact_log.hpp"
#include "operator_frames.hpp"
#include "plant_params.hpp"
#include "scenarios.hpp"
#include "softjoint/joint/joint_state.hpp"

using namespace softjoint;

namespace {

struct Options {
  std::string scenario = "table1", mode = "mpc4", controller_file, against, out = "inprocess.exact";
  std::vector<std::string> sets;
  uint64_t seed = 1;
  double duration_s = -1.0;
  bool raw = false;
  bool no_run = false;
  int node = 1;
};

// The in-process run of the scenario (bus-rounded unless o.raw); its exact log goes to o.out.
bool run_in_process(const Options& o, std::string* error) {
  const uint8_t m = static_cast<uint8_t>(o.mode == "mpc2" ? joint::ControlMode::kBaselineMpc
                                                          : joint::ControlMode::kPositionStiffnessMpc);
  closed_loop::Scenario sc;
  if (!closed_loop::builtin_scenario(o.scenario, m, &sc)) {
    *error = "unknown scenario " + o.scenario;
    return false;
  }
  if (o.duration_s > 0) {
    sc.duration_s = o.duration_s;
    const uint64_t end_us = closed_loop::to_us(o.duration_s);
    while (!sc.operator_events.empty() && sc.operator_events.back().at_us > end_us) sc.operator_events.pop_back();
  }
  sc.seed = o.seed;
  if (!o.raw && !nodes::quantize_for_bus(&sc, static_cast<uint8_t>(o.node))) {
    *error = "the scenario cannot be sent over the bus";
    return false;
  }
  std::string controller_file = o.controller_file;
  if (controller_file.empty()) {
    controller_file = closed_loop::controller_params_path("controller_tuned.ini");
    if (std::FILE* f = std::fopen(controller_file.c_str(), "r")) {
      std::fclose(f);
    } else {
      controller_file = closed_loop::controller_params_path("controller_identified.ini");
    }
  }
  joint::ControllerConfig config;
  sim::PlantParams plant;
  if (!closed_loop::load_controller_config(controller_file, o.sets, &config, error) ||
      !closed_loop::make_plant_params(sc, sim::nominal_plant_params_path(), &plant, error)) {
    return false;
  }
  auto controller = std::make_unique<joint::JointController>();
  if (controller->configure(config) != joint::ConfigError::kOk) {
    *error = "configuration refused";
    return false;
  }
  closed_loop::InProcessController endpoint(controller.get());
  closed_loop::RunLog log;
  return closed_loop::run_lockstep(sc, plant, &endpoint, &log, error) && nodes::write_exact_log(log, o.out, error);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has = i + 1 < argc;
    if (a == "--raw") o.raw = true;
    else if (a == "--no-run") o.no_run = true;
    else if (a == "--scenario" && has) o.scenario = argv[++i];
    else if (a == "--mode" && has) o.mode = argv[++i];
    else if (a == "--controller" && has) o.controller_file = argv[++i];
    else if (a == "--set" && has) o.sets.push_back(argv[++i]);
    else if (a == "--seed" && has) o.seed = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--duration" && has) o.duration_s = std::atof(argv[++i]);
    else if (a == "--node" && has) o.node = std::atoi(argv[++i]);
    else if (a == "--against" && has) o.against = argv[++i];
    else if (a == "--out" && has) o.out = argv[++i];
    else {
      std::fprintf(stderr,
                   "usage: softjoint_bus_compare [--scenario NAME] [--mode mpc4|mpc2] [--controller FILE] "
                   "[--set k=v]... [--seed N] [--duration S] [--raw] [--out FILE] [--against BUS_EXACT_LOG] "
                   "[--no-run]\n");
      return 2;
    }
  }
  if (o.no_run && o.against.empty()) {
    std::fprintf(stderr, "softjoint_bus_compare: --no-run needs --against\n");
    return 2;
  }
  std::string error;
  if (!o.no_run && !run_in_process(o, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  if (o.against.empty()) return 0;
  nodes::LogDifference d;
  if (!nodes::compare_exact_logs(o.out, o.against, &d, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  std::printf("%s %s vs bus run: %s (%zu / %zu lines%s), max |theta difference| %.3g rad\n", o.scenario.c_str(),
              o.raw ? "in process (unrounded setpoints)" : "in process (bus-rounded setpoints)",
              d.identical ? "BIT-IDENTICAL" : "DIFFERENT", d.rows_a, d.rows_b,
              d.identical ? "" : (", first difference at line " + std::to_string(d.first_differing_line)).c_str(),
              d.max_theta_difference_rad);
  return d.identical || o.raw ? 0 : 1;
}
