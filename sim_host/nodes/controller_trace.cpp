#include "controller_trace.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <type_traits>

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
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) {
    *error = "cannot write " + path + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

// Binary records, a tag byte then the struct: printing 9 digits per float per tick was a measurable part of the
// controller node's tick under the emulated VM. Same machine only, like the raw run log.
namespace {
constexpr char kRowTag = 'T';
constexpr char kRefusalTag = 'R';
static_assert(std::is_trivially_copyable_v<TraceRow> && std::is_trivially_copyable_v<closed_loop::Refusal>);
}  // namespace

void TraceWriter::row(const TraceRow& r) {
  if (file_ == nullptr) return;
  std::fputc(kRowTag, file_);
  std::fwrite(&r, sizeof r, 1, file_);
}

void TraceWriter::refusal(const closed_loop::Refusal& r) {
  if (file_ == nullptr) return;
  std::fputc(kRefusalTag, file_);
  std::fwrite(&r, sizeof r, 1, file_);
}

void TraceWriter::flush() {
  if (file_ != nullptr) std::fflush(file_);
}

void TraceWriter::close() {
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
}

bool read_trace(const std::string& path, Trace* trace, std::string* error) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    *error = "cannot read " + path + ": " + std::strerror(errno);
    return false;
  }
  trace->rows.clear();
  trace->refusals.clear();
  bool ok = true;
  long record = 0;
  for (int tag; ok && (tag = std::fgetc(f)) != EOF; ++record) {
    if (tag == kRowTag) {
      TraceRow r;
      ok = std::fread(&r, sizeof r, 1, f) == 1;
      if (ok) trace->rows.push_back(r);
    } else if (tag == kRefusalTag) {
      closed_loop::Refusal r;
      ok = std::fread(&r, sizeof r, 1, f) == 1;
      if (ok) trace->refusals.push_back(r);
    } else {
      ok = false;
    }
  }
  std::fclose(f);
  // A record cut short is what a trace still being written looks like: the plant node retries.
  if (!ok) *error = path + " record " + std::to_string(record) + ": malformed or incomplete";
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
