#include "controller_trace.hpp"

#include <cinttypes>
#include <cmath>
#include <cstring>

namespace softjoint::nodes {

TraceRow trace_row(uint64_t now_us, const joint::ControllerStatus& s, const joint::TickOutputs& out) {
  TraceRow r;
  r.now_us = now_us;
  r.theta_goal_rad = s.theta_goal_rad;
  r.stiffness_pressure_kPa = s.stiffness_pressure_kPa;
  r.theta_estimate_rad = s.theta_rad;
  r.thetadot_estimate_rad_per_s = s.thetadot_rad_per_s;
  r.gyro_bias_estimate_rad_per_s = s.gyro_bias_rad_per_s;
  r.desired_pressure_kPa[0] = out.desired_pressure_kPa[0];
  r.desired_pressure_kPa[1] = out.desired_pressure_kPa[1];
  r.state = static_cast<int>(s.state);
  r.mode = static_cast<int>(s.mode);
  r.faults = static_cast<int>(s.latched_faults);
  r.mpc_iterations = s.mpc_iterations;
  r.mpc_ran = out.mpc_ran ? 1 : 0;
  return r;
}

TraceWriter::~TraceWriter() { close(); }

bool TraceWriter::open(const std::string& path, std::string* error) {
  close();
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) {
    *error = "cannot write " + path + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

void TraceWriter::row(const TraceRow& r) {
  if (file_ == nullptr) return;
  std::fprintf(file_, "T %" PRIu64 " %.9g %.9g %.9g %.9g %.9g %.9g %.9g %d %d %d %d %d\n", r.now_us,
               static_cast<double>(r.theta_goal_rad), static_cast<double>(r.stiffness_pressure_kPa),
               static_cast<double>(r.theta_estimate_rad), static_cast<double>(r.thetadot_estimate_rad_per_s),
               static_cast<double>(r.gyro_bias_estimate_rad_per_s), static_cast<double>(r.desired_pressure_kPa[0]),
               static_cast<double>(r.desired_pressure_kPa[1]), r.state, r.mode, r.faults, r.mpc_iterations,
               r.mpc_ran);
}

void TraceWriter::refusal(const closed_loop::Refusal& r) {
  if (file_ == nullptr) return;
  std::fprintf(file_, "R %" PRIu64 " %d %d\n", r.at_us, static_cast<int>(r.action), static_cast<int>(r.status));
}

void TraceWriter::flush() {
  if (file_ != nullptr) std::fflush(file_);
}

void TraceWriter::close() {
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
}

bool read_trace(const std::string& path, Trace* trace, std::string* error) {
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (f == nullptr) {
    *error = "cannot read " + path + ": " + std::strerror(errno);
    return false;
  }
  trace->rows.clear();
  trace->refusals.clear();
  char line[512];
  int line_no = 0;
  bool ok = true;
  while (std::fgets(line, sizeof line, f) != nullptr) {
    ++line_no;
    if (line[0] == 'T') {
      TraceRow r;
      double g = 0, ps = 0, est = 0, rate = 0, bias = 0, d0 = 0, d1 = 0;
      if (std::sscanf(line, "T %" SCNu64 " %lf %lf %lf %lf %lf %lf %lf %d %d %d %d %d", &r.now_us, &g, &ps, &est,
                      &rate, &bias, &d0, &d1, &r.state, &r.mode, &r.faults, &r.mpc_iterations, &r.mpc_ran) != 13) {
        ok = false;
        break;
      }
      r.theta_goal_rad = static_cast<float>(g);
      r.stiffness_pressure_kPa = static_cast<float>(ps);
      r.theta_estimate_rad = static_cast<float>(est);
      r.thetadot_estimate_rad_per_s = static_cast<float>(rate);
      r.gyro_bias_estimate_rad_per_s = static_cast<float>(bias);
      r.desired_pressure_kPa[0] = static_cast<float>(d0);
      r.desired_pressure_kPa[1] = static_cast<float>(d1);
      trace->rows.push_back(r);
    } else if (line[0] == 'R') {
      closed_loop::Refusal r;
      int action = 0, status = 0;
      if (std::sscanf(line, "R %" SCNu64 " %d %d", &r.at_us, &action, &status) != 3) {
        ok = false;
        break;
      }
      r.action = static_cast<closed_loop::OperatorAction>(action);
      r.status = static_cast<joint::CommandStatus>(status);
      trace->refusals.push_back(r);
    }
  }
  std::fclose(f);
  if (!ok) *error = path + " line " + std::to_string(line_no) + ": malformed";
  return ok;
}

bool merge_trace(const Trace& trace, closed_loop::RunLog* log, std::string* error) {
  std::size_t j = 0;
  for (closed_loop::LogRow& row : log->rows) {
    const uint64_t t_us = static_cast<uint64_t>(std::llround(row.t_s * 1e6));
    while (j < trace.rows.size() && trace.rows[j].now_us < t_us) ++j;
    if (j == trace.rows.size() || trace.rows[j].now_us != t_us) {
      *error = "the controller trace has no tick at t = " + std::to_string(row.t_s) + " s";
      return false;
    }
    const TraceRow& r = trace.rows[j];
    row.theta_goal_rad = static_cast<double>(r.theta_goal_rad);
    row.stiffness_pressure_kPa = static_cast<double>(r.stiffness_pressure_kPa);
    row.theta_estimate_rad = static_cast<double>(r.theta_estimate_rad);
    row.thetadot_estimate_rad_per_s = static_cast<double>(r.thetadot_estimate_rad_per_s);
    row.gyro_bias_estimate_rad_per_s = static_cast<double>(r.gyro_bias_estimate_rad_per_s);
    row.desired_pressure_kPa[0] = static_cast<double>(r.desired_pressure_kPa[0]);
    row.desired_pressure_kPa[1] = static_cast<double>(r.desired_pressure_kPa[1]);
    row.state = r.state;
    row.mode = r.mode;
    row.faults = r.faults;
    row.mpc_iterations = r.mpc_iterations;
    row.mpc_ran = r.mpc_ran;
  }
  log->refusals = trace.refusals;
  return true;
}

}  // namespace softjoint::nodes
