#pragma once
// The controller node's per-tick trace: what the in-process log takes from the controller (its status and
// outputs) but the bus does not carry at full precision. In lockstep the controller node writes one record per
// tick; the plant node merges the file into its log after the run, so the bus run's CSV has the same columns,
// exact, as the in-process one. The file is binary (a tag byte and the struct per record, exact; the same
// machine reads it).

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "lockstep.hpp"
#include "softjoint/joint/joint_controller.hpp"

namespace softjoint::nodes {

struct TraceRow {
  uint64_t now_us = 0;
  float theta_goal_rad = 0.0f;
  float stiffness_pressure_kPa = 0.0f;
  float theta_estimate_rad = 0.0f;
  float thetadot_estimate_rad_per_s = 0.0f;
  float gyro_bias_estimate_rad_per_s = 0.0f;
  float desired_pressure_kPa[2] = {0.0f, 0.0f};
  int state = 0;
  int mode = 0;
  int faults = 0;
  int mpc_iterations = 0;
  int mpc_ran = 0;
};

TraceRow trace_row(uint64_t now_us, const joint::ControllerStatus& status, const joint::TickOutputs& outputs);

class TraceWriter {
 public:
  ~TraceWriter();
  bool open(const std::string& path, std::string* error);
  void row(const TraceRow& r);
  void refusal(const closed_loop::Refusal& r);
  void flush();
  void close();
  bool is_open() const { return file_ != nullptr; }

 private:
  std::FILE* file_ = nullptr;
};

struct Trace {
  std::vector<TraceRow> rows;
  std::vector<closed_loop::Refusal> refusals;
};

bool read_trace(const std::string& path, Trace* trace, std::string* error);

// Fills the controller columns and the refusals of *log from the trace (rows matched by time). False with a
// reason when a log row has no trace row of its time.
bool merge_trace(const Trace& trace, closed_loop::RunLog* log, std::string* error);

}  // namespace softjoint::nodes
