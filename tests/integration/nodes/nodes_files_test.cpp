// The nodes' files and small helpers, without a bus: the raw run log (run_log_file.hpp), the controller trace
// (controller_trace.hpp: binary records, merge into a log) and the latency histogram (latency_histogram.hpp).

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "controller_trace.hpp"
#include "latency_histogram.hpp"
#include "run_log_file.hpp"

namespace {

using namespace softjoint;

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "/nodes_files_" + std::to_string(::getpid()) + "_" + name;
}

closed_loop::RunLog sample_log(int rows) {
  closed_loop::RunLog log;
  log.scenario = "table1";
  log.seed = 42;
  for (int i = 0; i < rows; ++i) {
    closed_loop::LogRow r;
    r.t_s = (i + 1) * 1e-3;
    r.theta_rad = 0.1 * i + 1.0 / 3.0;  // not a short binary fraction: exactness shows
    r.pressure_kPa[1] = -1.0 / 7.0 * i;
    r.state = i % 5;
    r.faults = i * 3;
    log.rows.push_back(r);
  }
  log.refusals.push_back({2000, closed_loop::OperatorAction::kSetMode, joint::CommandStatus::kRefusedNotArmed});
  return log;
}

void truncate_by_one(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  ASSERT_FALSE(bytes.empty());
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<long>(bytes.size() - 1));
}

TEST(RunLogFile, RoundTripIsExact) {
  const closed_loop::RunLog log = sample_log(50);
  const std::string path = temp_path("roundtrip.raw");
  std::string error;
  ASSERT_TRUE(nodes::write_run_log(log, path, &error)) << error;
  closed_loop::RunLog back;
  ASSERT_TRUE(nodes::read_run_log(path, &back, &error)) << error;
  EXPECT_EQ(back.scenario, "table1");
  EXPECT_EQ(back.seed, 42u);
  EXPECT_TRUE(closed_loop::logs_identical(log, back));
  std::remove(path.c_str());
}

TEST(RunLogFile, RefusesTruncatedAndForeignFiles) {
  const std::string path = temp_path("truncated.raw");
  std::string error;
  ASSERT_TRUE(nodes::write_run_log(sample_log(3), path, &error)) << error;
  truncate_by_one(path);
  closed_loop::RunLog back;
  EXPECT_FALSE(nodes::read_run_log(path, &back, &error));
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;
  std::ofstream(path, std::ios::trunc) << "T 1 2 3\nnot a run log at all, but long enough for a header\n";
  EXPECT_FALSE(nodes::read_run_log(path, &back, &error));
  EXPECT_NE(error.find("not a run log"), std::string::npos) << error;
  EXPECT_FALSE(nodes::read_run_log(temp_path("missing.raw"), &back, &error));
  std::remove(path.c_str());
}

nodes::TraceRow trace_row_at(uint64_t us) {
  nodes::TraceRow r;
  r.now_us = us;
  r.theta_goal_rad = -1.0472f;
  r.stiffness_pressure_kPa = 68.95f;
  r.theta_estimate_rad = 1.0f / 3.0f + static_cast<float>(us) * 1e-6f;
  r.desired_pressure_kPa[1] = 12.5f;
  r.state = 3;
  r.mode = 2;
  r.faults = 16;
  r.mpc_iterations = 7;
  r.mpc_ran = 1;
  return r;
}

TEST(ControllerTrace, RecordsReadBackAndMergeByTime) {
  const std::string path = temp_path("trace.bin");
  std::string error;
  {
    nodes::TraceWriter w;
    ASSERT_TRUE(w.open(path, &error)) << error;
    for (uint64_t us = 1000; us <= 3000; us += 1000) w.row(trace_row_at(us));
    w.refusal({2000, closed_loop::OperatorAction::kArm, joint::CommandStatus::kRefusedFaultLatched});
  }
  nodes::Trace trace;
  ASSERT_TRUE(nodes::read_trace(path, &trace, &error)) << error;
  ASSERT_EQ(trace.rows.size(), 3u);
  ASSERT_EQ(trace.refusals.size(), 1u);
  EXPECT_EQ(trace.refusals[0].status, joint::CommandStatus::kRefusedFaultLatched);
  EXPECT_EQ(trace.rows[2].now_us, 3000u);
  EXPECT_EQ(trace.rows[2].theta_estimate_rad, trace_row_at(3000).theta_estimate_rad);  // exact

  closed_loop::RunLog log = sample_log(3);  // rows at 1, 2, 3 ms
  ASSERT_TRUE(nodes::merge_trace(trace, &log, &error)) << error;
  EXPECT_EQ(log.rows[1].theta_estimate_rad, static_cast<double>(trace_row_at(2000).theta_estimate_rad));
  EXPECT_EQ(log.rows[1].theta_goal_rad, static_cast<double>(-1.0472f));
  EXPECT_EQ(log.rows[0].state, 3);
  EXPECT_EQ(log.rows[0].faults, 16);
  EXPECT_EQ(log.rows[2].mpc_iterations, 7);
  ASSERT_EQ(log.refusals.size(), 1u);
  EXPECT_EQ(log.refusals[0].action, closed_loop::OperatorAction::kArm);

  closed_loop::RunLog longer = sample_log(4);  // a 4 ms row the trace does not have
  EXPECT_FALSE(nodes::merge_trace(trace, &longer, &error));
  EXPECT_NE(error.find("no tick"), std::string::npos) << error;

  truncate_by_one(path);  // a trace still being written: its last record is cut short
  EXPECT_FALSE(nodes::read_trace(path, &trace, &error));
  std::remove(path.c_str());
}

TEST(LatencyHistogram, BinsPercentilesAndMissedDeadlines) {
  nodes::LatencyHistogram h(100);
  for (int i = 0; i < 98; ++i) h.add(5000);  // 5 us
  h.add(-3000);                             // early wake-ups count as 0
  h.add(250000);                            // 250 us: the last bin
  h.add_missed();
  EXPECT_EQ(h.count(), 100u);
  EXPECT_EQ(h.missed(), 1u);
  EXPECT_EQ(h.bin(5), 98u);
  EXPECT_EQ(h.bin(0), 1u);
  EXPECT_EQ(h.bin(99), 1u);
  EXPECT_EQ(h.min_ns(), 0);
  EXPECT_EQ(h.max_ns(), 250000);
  EXPECT_DOUBLE_EQ(h.avg_ns(), (98.0 * 5000 + 250000) / 100.0);
  EXPECT_EQ(h.percentile_us(0.5), 5);
  EXPECT_EQ(h.percentile_us(1.0), 99);
}

}  // namespace
