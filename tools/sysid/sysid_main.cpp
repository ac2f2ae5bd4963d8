// sysid: run the paper's identification on the simulator and write the controller's parameter file.
//   sysid [--out FILE] [--surface-csv FILE] [--short] [--seed N] [--plant FILE] [--set key=value]...
//         [--kp K] [--ki K] [--kd K]   (the pressure PID; default: the shipped kp and ki, kd 0: sysid.cpp says why)
#include <cstdio>
#include <filesystem>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "sysid.hpp"

int main(int argc, char** argv) {
  using namespace softjoint;
  std::string out_path = "build/sysid/controller_params.ini";
  std::string surface_csv;
  std::string plant_path = sim::nominal_plant_params_path();
  std::vector<std::string> overrides;
  bool short_run = false;
  uint64_t seed = 1;
  double kp = -1.0, ki = -1.0, kd = -1.0;  // < 0: the shipped loop's (short_config)
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "sysid: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--out") out_path = next();
    else if (a == "--surface-csv") surface_csv = next();
    else if (a == "--short") short_run = true;
    else if (a == "--seed") seed = std::strtoull(next().c_str(), nullptr, 10);
    else if (a == "--plant") plant_path = next();
    else if (a == "--set") overrides.push_back(next());
    else if (a == "--kp") kp = std::atof(next().c_str());
    else if (a == "--ki") ki = std::atof(next().c_str());
    else if (a == "--kd") kd = std::atof(next().c_str());
    else {
      std::fprintf(stderr,
                   "usage: sysid [--out FILE] [--surface-csv FILE] [--short] [--seed N] [--plant FILE] "
                   "[--set key=value]... [--kp K] [--ki K] [--kd K]\n");
      return 2;
    }
  }
  sim::PlantParams plant;
  std::string error;
  if (!sim::load_plant_params(plant_path, &plant, &error) || !sim::apply_plant_overrides(overrides, &plant, &error)) {
    std::fprintf(stderr, "sysid: %s\n", error.c_str());
    return 1;
  }
  sysid::SysidConfig config = sysid::short_config(plant, seed);
  if (!short_run) {
    const sysid::SysidConfig full{};
    config.grid_min_kPa = full.grid_min_kPa;
    config.grid_max_kPa = full.grid_max_kPa;
    config.grid_step_kPa = full.grid_step_kPa;
    config.torque_levels_Nm = full.torque_levels_Nm;
    config.angle_steps_kPa = full.angle_steps_kPa;
    config.stiffness_grid_kPa = full.stiffness_grid_kPa;
  }
  if (kp >= 0.0) config.pid.kp_per_kPa = kp;
  if (ki >= 0.0) config.pid.ki_per_kPa_s = ki;
  if (kd >= 0.0) config.pid.kd_s_per_kPa = kd;
  sysid::SysidResult result;
  if (!sysid::run_sysid(config, &result)) {
    std::fprintf(stderr, "sysid: %s\n", result.error.c_str());
    return 1;
  }
  const std::filesystem::path parent = std::filesystem::path(out_path).parent_path();
  std::error_code ec;
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);  // a failure shows up in the write below
  if (!sysid::write_controller_params(out_path, config, result, &error)) {
    std::fprintf(stderr, "sysid: %s\n", error.c_str());
    return 1;
  }
  if (!surface_csv.empty()) {
    std::ofstream csv(surface_csv);
    csv << "p0_kPa,p1_kPa,theta_rad\n";
    for (const auto& p : result.surface) csv << p.p0_kPa << "," << p.p1_kPa << "," << p.theta_rad << "\n";
  }
  std::printf("%s", sysid::format_report(config, result).c_str());
  std::printf("wrote %s\n", out_path.c_str());
  return 0;
}
