#include "exact_log.hpp"

#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

namespace softjoint::nodes {

bool write_exact_log(const closed_loop::RunLog& log, const std::string& path, std::string* error) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    *error = "cannot write " + path + ": " + std::strerror(errno);
    return false;
  }
  for (const closed_loop::LogRow& r : log.rows) {
    // theta (truth) is the 4th field: compare_exact_logs reads it back.
    std::fprintf(f, "%a %a %a %a %a %a %a %a %a %a %a %a %a %a %a %a %d %d %d %d %d\n", r.t_s,
                 r.theta_goal_rad, r.stiffness_pressure_kPa, r.theta_rad, r.thetadot_rad_per_s, r.theta_estimate_rad,
                 r.thetadot_estimate_rad_per_s, r.gyro_bias_estimate_rad_per_s, r.gyro_measured_rad_per_s,
                 r.pressure_kPa[0],
                 r.pressure_kPa[1], r.desired_pressure_kPa[0], r.desired_pressure_kPa[1], r.valve_command[0],
                 r.valve_command[1], r.external_torque_Nm, r.state, r.mode, r.faults, r.mpc_iterations, r.mpc_ran);
  }
  for (const closed_loop::Refusal& r : log.refusals) {
    std::fprintf(f, "refusal %" PRIu64 " %d %d\n", r.at_us, static_cast<int>(r.action), static_cast<int>(r.status));
  }
  const bool ok = std::fclose(f) == 0;
  if (!ok) *error = "cannot write " + path;
  return ok;
}

namespace {
bool theta_of(const std::string& line, double* theta) {
  const char* p = line.c_str();
  char* end = nullptr;
  for (int i = 0; i < 4; ++i) {
    const double v = std::strtod(p, &end);
    if (end == p) return false;
    p = end;
    if (i == 3) *theta = v;
  }
  return true;
}
}  // namespace

bool compare_exact_logs(const std::string& path_a, const std::string& path_b, LogDifference* out,
                        std::string* error) {
  std::ifstream a(path_a), b(path_b);
  if (!a || !b) {
    *error = "cannot read " + (a ? path_b : path_a);
    return false;
  }
  *out = LogDifference{};
  std::string la, lb;
  long line = 0;
  for (;;) {
    const bool ga = static_cast<bool>(std::getline(a, la));
    const bool gb = static_cast<bool>(std::getline(b, lb));
    if (!ga && !gb) break;
    ++line;
    if (ga) ++out->rows_a;
    if (gb) ++out->rows_b;
    if (ga != gb || la != lb) {
      if (out->identical) out->first_differing_line = line;
      out->identical = false;
    }
    double ta = 0, tb = 0;
    if (ga && gb && theta_of(la, &ta) && theta_of(lb, &tb)) {
      out->max_theta_difference_rad = std::fmax(out->max_theta_difference_rad, std::fabs(ta - tb));
    }
  }
  return true;
}

}  // namespace softjoint::nodes
