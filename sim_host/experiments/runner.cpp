#include "runner.hpp"

#include <filesystem>
#include <memory>

#include "softjoint/joint/joint_controller.hpp"

namespace softjoint::experiments {

bool run_scenario(const RunContext& ctx, const joint::ControllerConfig& config, closed_loop::Scenario scenario,
                  closed_loop::RunLog* log, std::string* error, bool keep_seed) {
  if (!keep_seed) scenario.seed = ctx.seed;
  for (const std::string& o : ctx.plant_overrides) scenario.plant_overrides.push_back(o);
  sim::PlantParams plant;
  if (!closed_loop::make_plant_params(scenario, ctx.plant_file, &plant, error)) return false;
  // The controller holds the MPC's fixed-size matrices: keep it off the stack.
  auto controller = std::make_unique<joint::JointController>();
  const joint::ConfigError ce = controller->configure(config);
  if (ce != joint::ConfigError::kOk) {
    *error = std::string("controller configuration refused: ") + joint::to_string(ce);
    return false;
  }
  closed_loop::InProcessController endpoint(controller.get());
  return closed_loop::run_lockstep(scenario, plant, &endpoint, log, error);
}

Series series(const closed_loop::RunLog& log, double t_from_s, double t_to_s) {
  Series s;
  for (const closed_loop::LogRow& r : log.rows) {
    if (r.t_s < t_from_s || r.t_s > t_to_s) continue;
    s.t_s.push_back(r.t_s);
    s.goal_rad.push_back(r.theta_goal_rad);
    s.theta_rad.push_back(r.theta_rad);
  }
  return s;
}

int faults_seen(const closed_loop::RunLog& log) {
  int f = 0;
  for (const closed_loop::LogRow& r : log.rows) f |= r.faults;
  return f;
}

bool write_csv(const RunContext& ctx, const closed_loop::RunLog& log, const std::string& file_name,
               std::string* error) {
  return closed_loop::write_log_csv(log, ctx.out_dir + "/" + file_name, ctx.csv_decimation, error);
}

bool make_directories(const std::string& path, std::string* error) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) {
    *error = "cannot create '" + path + "': " + ec.message();
    return false;
  }
  return true;
}

}  // namespace softjoint::experiments
