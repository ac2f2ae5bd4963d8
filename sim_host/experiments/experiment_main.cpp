// softjoint_experiment NAME [--out DIR] [--seed N] [--controller FILE] [--set key=value]...
//                          [--plant FILE] [--plant-set key=value]... [--decimate N] [--hours H]
// Runs one experiment of issue 4 (or `list`), writes DIR/NAME/*.csv, DIR/NAME/controller.ini (the complete
// configuration that ran) and DIR/NAME/summary.json. DIR defaults to <source>/build/experiments.

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "controller_config_file.hpp"
#include "experiments.hpp"
#include "plant_params.hpp"

namespace {

int usage() {
  std::fprintf(stderr,
               "usage: softjoint_experiment NAME|list [--out DIR] [--seed N] [--controller FILE] [--set key=value]...\n"
               "                            [--plant FILE] [--plant-set key=value]... [--decimate N] [--hours H]\n"
               "  --set       a controller key (sim_host/closed_loop/controller_config_file.hpp)\n"
               "  --plant-set a plant key (sim_host/params/plant_nominal.ini)\n"
               "  --hours     simulated hours of the soak (default 1)\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace softjoint;
  if (argc < 2) return usage();
  const std::string name = argv[1];
  if (name == "list") {
    for (const auto& e : experiments::experiments()) std::printf("%-12s %s\n", e.name, e.description);
    return 0;
  }
  const experiments::Experiment* exp = experiments::find_experiment(name);
  if (exp == nullptr) {
    std::fprintf(stderr, "softjoint_experiment: unknown experiment '%s' (try `list`)\n", name.c_str());
    return 2;
  }
  std::string out_base = std::string(SOFTJOINT_SOURCE_DIR) + "/build/experiments";
  std::string controller_file = closed_loop::controller_params_path("controller_tuned.ini");
  std::vector<std::string> controller_sets;
  experiments::RunContext ctx;
  ctx.plant_file = sim::nominal_plant_params_path();
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string* out) {
      if (i + 1 >= argc) return false;
      *out = argv[++i];
      return true;
    };
    std::string v;
    if (a == "--out" && value(&v)) {
      out_base = v;
    } else if (a == "--seed" && value(&v)) {
      ctx.seed = std::strtoull(v.c_str(), nullptr, 10);
    } else if (a == "--controller" && value(&v)) {
      controller_file = v;
    } else if (a == "--set" && value(&v)) {
      controller_sets.push_back(v);
    } else if (a == "--plant" && value(&v)) {
      ctx.plant_file = v;
    } else if (a == "--plant-set" && value(&v)) {
      ctx.plant_overrides.push_back(v);
    } else if (a == "--decimate" && value(&v)) {
      ctx.csv_decimation = std::atoi(v.c_str());
    } else if (a == "--hours" && value(&v)) {
      ctx.soak_hours = std::strtod(v.c_str(), nullptr);
    } else {
      return usage();
    }
  }
  std::string error;
  if (!closed_loop::load_controller_config(controller_file, controller_sets, &ctx.controller, &error)) {
    std::fprintf(stderr, "softjoint_experiment: %s\n", error.c_str());
    return 1;
  }
  ctx.out_dir = out_base + "/" + name;
  if (!experiments::make_directories(ctx.out_dir, &error)) {
    std::fprintf(stderr, "softjoint_experiment: %s\n", error.c_str());
    return 1;
  }
  {
    std::ofstream cfg(ctx.out_dir + "/controller.ini");
    cfg << "# The complete controller configuration of this run (" << controller_file << " + --set)\n"
        << closed_loop::format_controller_config(ctx.controller);
  }
  experiments::JsonObject summary;
  summary.text("experiment", name).integer("seed", static_cast<long long>(ctx.seed));
  summary.text("controller_file", controller_file).text("plant_file", ctx.plant_file);
  if (!exp->run(ctx, &summary, &error)) {
    std::fprintf(stderr, "softjoint_experiment %s: %s\n", name.c_str(), error.c_str());
    return 1;
  }
  const std::string path = ctx.out_dir + "/summary.json";
  std::ofstream out(path);
  out << summary.dump() << "\n";
  if (!out) {
    std::fprintf(stderr, "softjoint_experiment: cannot write %s\n", path.c_str());
    return 1;
  }
  std::printf("%s written\n", path.c_str());
  return 0;
}
