#include "lockstep.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "plant_params.hpp"

namespace softjoint::closed_loop {
namespace {

// Records every call with its time, and returns a known valve command.
class RecordingEndpoint : public ControllerEndpoint {
 public:
  std::vector<std::string> calls;
  std::vector<joint::TickInputs> inputs;
  joint::CommandStatus answer = joint::CommandStatus::kAccepted;
  joint::CommandStatus command(const OperatorEvent& e, uint64_t now_us) override {
    calls.push_back("cmd" + std::to_string(static_cast<int>(e.action)) + "@" + std::to_string(now_us));
    return answer;
  }
  void operator_alive(uint64_t now_us) override { calls.push_back("alive@" + std::to_string(now_us)); }
  joint::TickOutputs tick(const joint::TickInputs& in) override {
    calls.push_back("tick@" + std::to_string(in.now_us));
    inputs.push_back(in);
    joint::TickOutputs out;
    out.valve_command[0] = 0.5f;
    out.valve_command[1] = 0.0f;
    return out;
  }
  joint::ControllerStatus status() const override { return joint::ControllerStatus{}; }
};

sim::PlantParams nominal() {
  sim::PlantParams p;
  std::string error;
  EXPECT_TRUE(sim::load_plant_params(sim::nominal_plant_params_path(), &p, &error)) << error;
  return p;
}

TEST(Lockstep, TheCanonicalOrderHeartbeatEventsTick) {
  Scenario s;
  s.duration_s = 0.2;
  s.heartbeat_period_ticks = 100;
  add_operator_event(&s, arm_at(0.0));       // due in tick 0 (now 1000 us)
  add_operator_event(&s, mode_at(0.1, 2));   // due exactly at 100000 us
  add_operator_event(&s, mode_at(0.1005, 2));  // between ticks: the next tick
  RecordingEndpoint ep;
  RunLog log;
  std::string error;
  ASSERT_TRUE(run_lockstep(s, nominal(), &ep, &log, &error)) << error;
  ASSERT_EQ(log.rows.size(), 200u);
  EXPECT_EQ(ep.calls[0], "cmd0@1000");
  EXPECT_EQ(ep.calls[1], "tick@1000");
  // Tick 99: heartbeat first, then the due command, then the tick.
  const auto it = std::find(ep.calls.begin(), ep.calls.end(), "alive@100000");
  ASSERT_NE(it, ep.calls.end());
  EXPECT_EQ(*(it + 1), "cmd2@100000");
  EXPECT_EQ(*(it + 2), "tick@100000");
  EXPECT_EQ(*(it + 3), "cmd2@101000");
  EXPECT_EQ(ep.calls.back(), "tick@200000");
  EXPECT_DOUBLE_EQ(log.rows.back().t_s, 0.2);
  EXPECT_TRUE(log.refusals.empty());
  EXPECT_EQ(log.rows[5].valve_command[0], 0.5);
}

TEST(Lockstep, ValveCommandsReachThePlantAndRefusalsAreLogged) {
  Scenario s;
  s.duration_s = 0.3;
  add_operator_event(&s, arm_at(0.01));
  RecordingEndpoint ep;
  ep.answer = joint::CommandStatus::kRefusedBooting;
  RunLog log;
  std::string error;
  ASSERT_TRUE(run_lockstep(s, nominal(), &ep, &log, &error)) << error;
  ASSERT_EQ(log.refusals.size(), 1u);
  EXPECT_EQ(log.refusals[0].at_us, 10000u);
  EXPECT_EQ(log.refusals[0].status, joint::CommandStatus::kRefusedBooting);
  // u0 = 0.5 fills bladder 0; u1 = 0 closes valve 1, whose bladder only sees the motion's compression.
  EXPECT_GT(log.rows.back().pressure_kPa[0], 20.0);
  EXPECT_GT(log.rows.back().pressure_kPa[0], 2.0 * log.rows.back().pressure_kPa[1]);
  EXPECT_EQ(log.rows.back().valve_command[1], 0.0);
}

TEST(Lockstep, SensorDelayLineHoldsSamplesBack) {
  Scenario s;
  s.duration_s = 0.05;
  s.sensor_delay_ticks = 7;
  RecordingEndpoint ep;
  RunLog log;
  std::string error;
  ASSERT_TRUE(run_lockstep(s, nominal(), &ep, &log, &error)) << error;
  Scenario undelayed = s;
  undelayed.sensor_delay_ticks = 0;
  RecordingEndpoint ep0;
  RunLog log0;
  ASSERT_TRUE(run_lockstep(undelayed, nominal(), &ep0, &log0, &error)) << error;
  for (int k = 0; k < 7; ++k) {
    EXPECT_FALSE(ep.inputs[k].pressure_fresh) << k;
    EXPECT_FALSE(ep.inputs[k].imu_fresh) << k;
  }
  for (std::size_t k = 7; k < ep.inputs.size(); ++k) {
    EXPECT_EQ(ep.inputs[k].imu.accel_x_m_per_s2, ep0.inputs[k - 7].imu.accel_x_m_per_s2) << k;
    EXPECT_EQ(ep.inputs[k].pressure_fresh, ep0.inputs[k - 7].pressure_fresh) << k;
    EXPECT_EQ(ep.inputs[k].now_us, (k + 1) * 1000u);
  }
}

TEST(Lockstep, InvalidScenarioIsRefused) {
  Scenario s;  // zero duration
  RecordingEndpoint ep;
  RunLog log;
  std::string error;
  EXPECT_FALSE(run_lockstep(s, nominal(), &ep, &log, &error));
  EXPECT_FALSE(error.empty());
}

TEST(Lockstep, PlantParamsTakeTheScenarioOverrides) {
  Scenario s;
  s.plant_overrides = {"inertia_kg_m2=0.06"};
  sim::PlantParams p;
  std::string error;
  ASSERT_TRUE(make_plant_params(s, sim::nominal_plant_params_path(), &p, &error)) << error;
  EXPECT_EQ(p.inertia_kg_m2, 0.06);
  s.plant_overrides = {"inertia_kg_m2=-1"};
  EXPECT_FALSE(make_plant_params(s, sim::nominal_plant_params_path(), &p, &error));
  s.plant_overrides = {"nonsense=1"};
  EXPECT_FALSE(make_plant_params(s, sim::nominal_plant_params_path(), &p, &error));
}

TEST(Lockstep, CsvHasTheColumnsAndDecimates) {
  RunLog log;
  for (int i = 0; i < 10; ++i) {
    LogRow r;
    r.t_s = 0.001 * (i + 1);
    r.theta_rad = 0.5;
    log.rows.push_back(r);
  }
  const std::string path = ::testing::TempDir() + "/lockstep_test.csv";
  std::string error;
  ASSERT_TRUE(write_log_csv(log, path, 3, &error)) << error;
  std::ifstream f(path);
  std::string header, line;
  std::getline(f, header);
  EXPECT_EQ(header.substr(0, 19), "t_s,theta_goal_deg,");
  EXPECT_EQ(std::count(header.begin(), header.end(), ',') + 1, static_cast<long>(log_columns().size()));
  int lines = 0;
  std::string first;
  while (std::getline(f, line)) {
    if (lines == 0) first = line;
    ++lines;
  }
  EXPECT_EQ(lines, 4);  // rows 0, 3, 6, 9
  EXPECT_EQ(first.substr(0, 6), "0.001,");
  EXPECT_NE(first.find(",28.6479,"), std::string::npos);  // 0.5 rad in degrees
  std::remove(path.c_str());
  EXPECT_FALSE(write_log_csv(log, "/nonexistent/dir/x.csv", 1, &error));
}

TEST(Lockstep, LogsIdenticalSeesAnyDifference) {
  RunLog a;
  a.rows.resize(3);
  RunLog b = a;
  EXPECT_TRUE(logs_identical(a, b));
  b.rows[1].gyro_measured_rad_per_s = 1e-300;
  EXPECT_FALSE(logs_identical(a, b));
  b = a;
  b.rows[2].faults = 1;
  EXPECT_FALSE(logs_identical(a, b));
  b = a;
  b.refusals.push_back(Refusal{});
  EXPECT_FALSE(logs_identical(a, b));
  b = a;
  b.rows.pop_back();
  EXPECT_FALSE(logs_identical(a, b));
}

}  // namespace
}  // namespace softjoint::closed_loop
