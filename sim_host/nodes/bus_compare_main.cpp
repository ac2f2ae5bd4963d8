// softjoint_bus_compare: runs a scenario in process (closed_loop::run_lockstep with a JointController, as
// sim_host/experiments does) and compares its exact log with a bus run's (softjoint_plant_node --exact-log).
// By default the scenario's setpoints are first rounded as the bus rounds them (operator_frames.hpp), which is
// the reference the bus run must equal bit for bit; --raw compares against the unrounded scenario instead.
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

int main(int argc, char** argv) {
  std::string scenario_name = "table1", mode = "mpc4", controller_file, against, out = "inprocess.exact";
  std::vector<std::string> sets;
  uint64_t seed = 1;
  double duration_s = -1.0;
  bool raw = false;
  int node = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has = i + 1 < argc;
    if (a == "--raw") raw = true;
    else if (a == "--scenario" && has) scenario_name = argv[++i];
    else if (a == "--mode" && has) mode = argv[++i];
    else if (a == "--controller" && has) controller_file = argv[++i];
    else if (a == "--set" && has) sets.push_back(argv[++i]);
    else if (a == "--seed" && has) seed = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--duration" && has) duration_s = std::atof(argv[++i]);
    else if (a == "--node" && has) node = std::atoi(argv[++i]);
    else if (a == "--against" && has) against = argv[++i];
    else if (a == "--out" && has) out = argv[++i];
    else {
      std::fprintf(stderr,
                   "usage: softjoint_bus_compare [--scenario NAME] [--mode mpc4|mpc2] [--controller FILE] "
                   "[--set k=v]... [--seed N] [--duration S] [--raw] [--out FILE] [--against BUS_EXACT_LOG]\n");
      return 2;
    }
  }
  const uint8_t m = static_cast<uint8_t>(mode == "mpc2" ? joint::ControlMode::kBaselineMpc
                                                        : joint::ControlMode::kPositionStiffnessMpc);
  closed_loop::Scenario sc;
  if (!closed_loop::builtin_scenario(scenario_name, m, &sc)) {
    std::fprintf(stderr, "unknown scenario %s\n", scenario_name.c_str());
    return 2;
  }
  if (duration_s > 0) {
    sc.duration_s = duration_s;
    const uint64_t end_us = closed_loop::to_us(duration_s);
    while (!sc.operator_events.empty() && sc.operator_events.back().at_us > end_us) sc.operator_events.pop_back();
  }
  sc.seed = seed;
  if (!raw && !nodes::quantize_for_bus(&sc, static_cast<uint8_t>(node))) {
    std::fprintf(stderr, "the scenario cannot be sent over the bus\n");
    return 1;
  }
  if (controller_file.empty()) {
    controller_file = closed_loop::controller_params_path("controller_tuned.ini");
    if (std::FILE* f = std::fopen(controller_file.c_str(), "r")) {
      std::fclose(f);
    } else {
      controller_file = closed_loop::controller_params_path("controller_identified.ini");
    }
  }
  joint::ControllerConfig config;
  std::string error;
  sim::PlantParams plant;
  if (!closed_loop::load_controller_config(controller_file, sets, &config, &error) ||
      !closed_loop::make_plant_params(sc, sim::nominal_plant_params_path(), &plant, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  auto controller = std::make_unique<joint::JointController>();
  if (controller->configure(config) != joint::ConfigError::kOk) {
    std::fprintf(stderr, "configuration refused\n");
    return 1;
  }
  closed_loop::InProcessController endpoint(controller.get());
  closed_loop::RunLog log;
  if (!closed_loop::run_lockstep(sc, plant, &endpoint, &log, &error) || !nodes::write_exact_log(log, out, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  if (against.empty()) return 0;
  nodes::LogDifference d;
  if (!nodes::compare_exact_logs(out, against, &d, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  std::printf("%s %s vs bus run: %s (%zu / %zu lines%s), max |theta difference| %.3g rad\n",
              scenario_name.c_str(), raw ? "in process (unrounded setpoints)" : "in process (bus-rounded setpoints)",
              d.identical ? "BIT-IDENTICAL" : "DIFFERENT", d.rows_a, d.rows_b,
              d.identical ? "" : (", first difference at line " + std::to_string(d.first_differing_line)).c_str(),
              d.max_theta_difference_rad);
  return d.identical || raw ? 0 : 1;
}
