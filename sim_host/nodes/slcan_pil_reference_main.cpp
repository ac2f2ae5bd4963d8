// softjoint_pil_reference: the host's reference for the processor-in-the-loop test. Runs a scenario in process
// (closed_loop::run_lockstep, setpoints rounded as the bus rounds them, the default controller parameter file)
// with the controller scheduled one of two ways and writes the table1 summary JSON of that run:
//   --schedule combined  JointController::tick(): the MPC solved inside the tick (the host controller node)
//   --schedule split     tick_inner() + solve_mpc_step() with the result applied at the next inner tick -- the
//                        firmware's PendSV schedule in lockstep, where the MPC always finishes before the next
//                        lockstep tick arrives (firmware/boards/mps2_an386/app_main.cpp)
//   --set key=value      overrides a line of the parameter file (repeatable), e.g. mpc.work_budget=200000
//   --mpc-work           prints the MPC's work units per solve (median, p99, max, budget ran out) to stderr: the
//                        work meter's bound on the M4F instructions, to choose a budget without the 12 min PIL run
// The firmware in QEMU and the split reference run the same code on the same inputs; they differ only by the
// ARM and x86 floating point (libm, fused multiply-add), which is what the PIL tolerance has to cover.

#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "controller_config_file.hpp"
#include "exact_log.hpp"
#include "operator_frames.hpp"
#include "plant_params.hpp"
#include "scenarios.hpp"
#include "table1_summary.hpp"

using namespace softjoint;

namespace {

// The firmware's schedule: a due request is solved "in the background" and its result applied one tick later.
class SplitController final : public closed_loop::ControllerEndpoint {
 public:
  explicit SplitController(joint::JointController* c) : c_(c) {}
  joint::CommandStatus command(const closed_loop::OperatorEvent& e, uint64_t now_us) override {
    return closed_loop::apply_operator_event(c_, e, now_us);
  }
  void operator_alive(uint64_t now_us) override { closed_loop::apply_operator_alive(c_, now_us); }
  joint::TickOutputs tick(const joint::TickInputs& in) override {
    joint::MpcRequest request;
    const joint::TickOutputs out = c_->tick_inner(in, has_result_ ? &result_ : nullptr, &request);
    has_result_ = false;
    if (out.mpc_requested) {
      result_ = c_->solve_mpc_step(request);
      has_result_ = true;
      if (request.mode == joint::ControlMode::kPositionStiffnessMpc) work.push_back(c_->mpc().solution().work);
    }
    return out;
  }
  joint::ControllerStatus status() const override { return c_->status(); }
  std::vector<int> work;  // work units of each 4-state solve

 private:
  joint::JointController* c_;
  joint::MpcResult result_;
  bool has_result_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  std::string scenario_name = "table1", mode = "mpc4", schedule = "split", out_json, exact_log;
  double duration_s = -1.0;
  int node = 1;
  std::vector<std::string> overrides;
  bool mpc_work = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has = i + 1 < argc;
    if (a == "--scenario" && has) scenario_name = argv[++i];
    else if (a == "--mode" && has) mode = argv[++i];
    else if (a == "--schedule" && has) schedule = argv[++i];
    else if (a == "--duration" && has) duration_s = std::atof(argv[++i]);
    else if (a == "--json" && has) out_json = argv[++i];
    else if (a == "--exact-log" && has) exact_log = argv[++i];
    else if (a == "--set" && has) overrides.emplace_back(argv[++i]);
    else if (a == "--mpc-work") mpc_work = true;
    else {
      std::fprintf(stderr,
                   "usage: softjoint_pil_reference [--scenario table1] [--mode mpc4|mpc2] [--schedule split|combined]"
                   " [--duration S] [--json FILE] [--exact-log FILE] [--set key=value]... [--mpc-work]\n");
      return 2;
    }
  }
  if (schedule != "split" && schedule != "combined") {
    std::fprintf(stderr, "softjoint_pil_reference: --schedule split|combined\n");
    return 2;
  }
  const uint8_t m = static_cast<uint8_t>(mode == "mpc2" ? joint::ControlMode::kBaselineMpc
                                                        : joint::ControlMode::kPositionStiffnessMpc);
  closed_loop::Scenario sc;
  if (!closed_loop::builtin_scenario(scenario_name, m, &sc)) {
    std::fprintf(stderr, "unknown scenario %s\n", scenario_name.c_str());
    return 2;
  }
  if (duration_s > 0) {
    // As the plant node cuts it (plant_node_main.cpp).
    sc.duration_s = duration_s;
    const uint64_t end_us = closed_loop::to_us(duration_s);
    while (!sc.operator_events.empty() && sc.operator_events.back().at_us > end_us) sc.operator_events.pop_back();
    while (!sc.plant_events.empty() && sc.plant_events.back().at_us > end_us) sc.plant_events.pop_back();
  }
  if (!nodes::quantize_for_bus(&sc, static_cast<uint8_t>(node))) {
    std::fprintf(stderr, "the scenario cannot be sent over the bus\n");
    return 1;
  }
  std::string controller_file = closed_loop::controller_params_path("controller_tuned.ini");
  joint::ControllerConfig config;
  std::string error;
  sim::PlantParams plant;
  if (!closed_loop::load_controller_config(controller_file, overrides, &config, &error) ||
      !closed_loop::make_plant_params(sc, sim::nominal_plant_params_path(), &plant, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  auto controller = std::make_unique<joint::JointController>();
  if (controller->configure(config) != joint::ConfigError::kOk) {
    std::fprintf(stderr, "configuration refused\n");
    return 1;
  }
  closed_loop::InProcessController combined(controller.get());
  SplitController split(controller.get());
  closed_loop::ControllerEndpoint* endpoint = schedule == "split" ? static_cast<closed_loop::ControllerEndpoint*>(&split)
                                                                  : &combined;
  closed_loop::RunLog log;
  if (!closed_loop::run_lockstep(sc, plant, endpoint, &log, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  if (!exact_log.empty() && !nodes::write_exact_log(log, exact_log, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  if (mpc_work && !split.work.empty()) {
    std::vector<int> w = split.work;
    std::sort(w.begin(), w.end());
    const auto at = [&w](double q) { return w[static_cast<size_t>(q * static_cast<double>(w.size() - 1))]; };
    std::fprintf(stderr, "mpc_work solves %zu median %d p90 %d p99 %d max %d budget_exhausted %u\n", w.size(),
                 at(0.5), at(0.9), at(0.99), w.back(), controller->status().mpc_budget_exhausted);
  }
  double first_step_s = closed_loop::first_step_time_s(closed_loop::table1_sequence());
  if (scenario_name == "steps_short") first_step_s = 2.0;
  const std::string text = nodes::table1_variant_summary(log, first_step_s).dump();
  if (out_json.empty()) {
    std::printf("%s\n", text.c_str());
  } else {
    std::ofstream(out_json) << text << "\n";
  }
  return 0;
}
