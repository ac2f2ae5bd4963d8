// The controller node's board (linux_port.hpp) without a kernel bus: JointApp on a LinuxPort over loopback buses.
// Parameter storage (a set over the bus survives a restart; a bad CRC, another schema version, a truncated or
// overlong file are refused with a message, the defaults run and the heartbeat says so), the clock held against
// steps back, lockstep ticks counted by pump() and taken by the inner tick, refusals reported.

#include "linux_port.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "controller_config_file.hpp"
#include "softjoint/hal/linux/loopback_can_bus.hpp"
#include "softjoint/protocol/messages.hpp"
#include "softjoint/joint/parameter_table.hpp"
#include "softjoint_fw/app/joint_app.hpp"

namespace {

using namespace softjoint;
namespace proto = protocol;
using fw::app::StoredRecord;
constexpr uint8_t kNode = 1;

std::string temp_path(const std::string& name) {
  const std::string path = ::testing::TempDir() + "/linux_port_" + std::to_string(::getpid()) + "_" + name;
  std::remove(path.c_str());
  return path;
}

std::vector<char> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_bytes(const std::string& path, const std::vector<char>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// A clock the test sets, also backwards (hal::ManualClock refuses that).
class SettableClock final : public hal::Clock {
 public:
  int64_t now_ns() const override { return now; }
  int64_t now = 1'000'000'000;
};

// One boot of the node's board: loopback system and plant buses with an operator on the system bus.
struct Board {
  explicit Board(const std::string& param_file)
      : system_net(clock), plant_net(clock), system(system_net), plant(plant_net), op(system_net), sim(plant_net) {
    nodes::LinuxPortSettings s;
    s.param_file = param_file;
    port = std::make_unique<nodes::LinuxPort>(&system, &plant, &clock, s);
    app = std::make_unique<fw::app::JointApp>(port.get(), controller.get(), fw::app::MpcSchedule::kInline);
  }
  joint::ConfigError boot() {
    joint::ControllerConfig config;
    std::string error;
    EXPECT_TRUE(closed_loop::load_controller_config(closed_loop::controller_params_path("controller_tuned.ini"), {},
                                                    &config, &error))
        << error;
    return app->boot(config, joint::JointNodeSettings{});
  }
  void tick(int n = 1) {
    for (int i = 0; i < n; ++i) {
      clock.now += 1'000'000;
      app->inner_tick();
      if (port->take_mpc_request()) app->mpc_work();
      app->background();
    }
  }
  void send(const proto::ParamRequest& request) {
    proto::CanFrame f;
    ASSERT_EQ(proto::encode(kNode, request, &f), proto::EncodeStatus::kOk);
    ASSERT_EQ(op.send(f, 0), hal::CanStatus::kOk);
  }
  // The heartbeats the operator received so far.
  std::vector<proto::Heartbeat> heartbeats() {
    std::vector<proto::Heartbeat> out;
    proto::CanFrame f;
    while (op.receive(&f, nullptr, 0) == hal::CanStatus::kOk) {
      proto::Heartbeat hb;
      if (proto::decode(f, kNode, &hb) == proto::DecodeStatus::kOk) out.push_back(hb);
    }
    return out;
  }
  float param(uint16_t id) {
    float v = -1.0f;
    EXPECT_TRUE(app->node().get_param(id, &v));
    return v;
  }

  SettableClock clock;
  hal::LoopbackCanNetwork system_net, plant_net;
  hal::LoopbackCanBus system, plant, op, sim;
  std::unique_ptr<joint::JointController> controller = std::make_unique<joint::JointController>();
  std::unique_ptr<nodes::LinuxPort> port;
  std::unique_ptr<fw::app::JointApp> app;
};

const uint16_t kRate = softjoint::joint::find_parameter("telemetry_rate_hz")->bus_id;

// Boots a board on `file` and sets telemetry_rate_hz to 20 Hz over the bus; the set is stored.
void store_rate_20(const std::string& file) {
  Board b(file);
  ASSERT_EQ(b.boot(), joint::ConfigError::kOk);
  b.tick(5);
  proto::ParamRequest set;
  set.op = proto::ParamOp::kSet;
  set.param_id = kRate;
  set.value = 20.0f;
  b.send(set);
  b.tick(2);
  ASSERT_EQ(b.param(kRate), 20.0f);
  ASSERT_EQ(b.app->stats().param_stores, 1u);
}

TEST(LinuxPort, AParameterSetOverTheBusSurvivesARestart) {
  const std::string file = temp_path("restart.rec");
  {
    Board first(file);
    ASSERT_EQ(first.boot(), joint::ConfigError::kOk);
    EXPECT_EQ(first.app->stored_params(), proto::StoredParams::kNone);  // no file yet
    EXPECT_NE(first.param(kRate), 20.0f);
  }
  store_rate_20(file);
  Board second(file);
  ASSERT_EQ(second.boot(), joint::ConfigError::kOk);
  EXPECT_EQ(second.param(kRate), 20.0f);
  EXPECT_EQ(second.app->stored_params(), proto::StoredParams::kApplied);
  second.tick(150);
  const std::vector<proto::Heartbeat> hbs = second.heartbeats();
  ASSERT_FALSE(hbs.empty());
  for (const proto::Heartbeat& hb : hbs) EXPECT_EQ(hb.stored_params, proto::StoredParams::kApplied);
  std::remove(file.c_str());
}

// Each corruption is refused with a message naming the file and the reason; the defaults run and every heartbeat
// says stored_params refused.
TEST(LinuxPort, ABadCrcAnotherSchemaOrAMangledFileIsRefusedAndTheDefaultsRun) {
  const std::string file = temp_path("refused.rec");
  store_rate_20(file);
  const std::vector<char> good = read_bytes(file);
  ASSERT_GT(good.size(), 16u);
  float default_rate = 0.0f;
  {
    Board fresh(temp_path("none.rec"));
    ASSERT_EQ(fresh.boot(), joint::ConfigError::kOk);
    default_rate = fresh.param(kRate);
  }
  ASSERT_NE(default_rate, 20.0f);

  struct Case {
    const char* what;
    std::vector<char> bytes;
    std::string message;
  };
  std::vector<char> bad_crc = good;
  bad_crc[bad_crc.size() - 6] ^= 0x01;  // a bit of the last entry's value
  // Another schema version with a valid CRC, as an older build would have written it.
  fw::app::ParameterRecord record;
  record.count = 1;
  record.entries[0] = {kRate, 20.0f};
  uint8_t old[fw::app::kMaxParamRecordBytes];
  size_t old_size = 0;
  ASSERT_EQ(fw::app::encode_param_record(static_cast<uint16_t>(proto::kParamSchemaVersion - 1), record.entries, 1,
                                         old, sizeof old, &old_size),
            fw::app::ParamRecordStatus::kOk);
  std::vector<char> truncated(good.begin(), good.end() - 3);
  std::vector<char> overlong(fw::app::kMaxParamRecordBytes + 1, 0);
  const Case cases[] = {
      {"bad CRC", bad_crc, "CRC mismatch"},
      {"old schema", std::vector<char>(old, old + old_size),
       "another schema version (the file's " + std::to_string(proto::kParamSchemaVersion - 1) + ", this build's " +
           std::to_string(proto::kParamSchemaVersion) + ")"},
      {"truncated", truncated, "length is invalid"},
      {"overlong", overlong, "longer than any parameter record"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    write_bytes(file, c.bytes);
    Board b(file);
    ::testing::internal::CaptureStderr();
    ASSERT_EQ(b.boot(), joint::ConfigError::kOk);
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("parameter file " + file + " refused"), std::string::npos) << err;
    EXPECT_NE(err.find(c.message), std::string::npos) << err;
    EXPECT_NE(err.find("running the defaults"), std::string::npos) << err;
    EXPECT_EQ(b.param(kRate), default_rate);
    EXPECT_EQ(b.app->stored_params(), proto::StoredParams::kRefused);
    b.tick(150);
    const std::vector<proto::Heartbeat> hbs = b.heartbeats();
    ASSERT_FALSE(hbs.empty());
    for (const proto::Heartbeat& hb : hbs) EXPECT_EQ(hb.stored_params, proto::StoredParams::kRefused);
  }
  std::remove(file.c_str());
}

TEST(LinuxPort, WithoutAFileNothingIsStoredAndTheStoreIsCountedAsFailed) {
  Board b("");
  ASSERT_EQ(b.boot(), joint::ConfigError::kOk);
  EXPECT_EQ(b.app->stored_params(), proto::StoredParams::kNone);
  b.tick(5);
  proto::ParamRequest set;
  set.op = proto::ParamOp::kSet;
  set.param_id = kRate;
  set.value = 20.0f;
  b.send(set);
  b.tick(2);
  EXPECT_EQ(b.param(kRate), 20.0f);  // in effect until exit
  EXPECT_EQ(b.app->stats().param_stores, 0u);
  EXPECT_EQ(b.app->stats().param_store_failures, 1u);
}

TEST(LinuxPort, TheBoardsTimeNeverGoesBack) {
  SettableClock clock;
  hal::LoopbackCanNetwork system_net(clock), plant_net(clock);
  hal::LoopbackCanBus system(system_net), plant(plant_net);
  nodes::LinuxPort port(&system, &plant, &clock, nodes::LinuxPortSettings{});
  EXPECT_EQ(port.now_us(), 0u);
  clock.now += 2'500'000;
  EXPECT_EQ(port.now_us(), 2500u);
  clock.now -= 1'000'000;  // the clock steps back 1 ms
  EXPECT_EQ(port.now_us(), 2500u);
  EXPECT_EQ(port.counters().clock_steps_back, 1u);
  clock.now += 2'000'000;
  EXPECT_EQ(port.now_us(), 3500u);
  port.start_clock_at(10'000);  // after a lockstep run: on from its last tick's time
  EXPECT_EQ(port.now_us(), 10'000u);
  clock.now += 1'000'000;
  EXPECT_EQ(port.now_us(), 11'000u);
  clock.now -= 50'000'000'000;  // before the origin
  EXPECT_EQ(port.now_us(), 11'000u);
  EXPECT_EQ(port.counters().clock_steps_back, 2u);
  EXPECT_EQ(port.work_per_count(), 1u);
  EXPECT_EQ(port.work_per_second(), 1'000'000'000u);  // work in ns: instructions are not countable on Linux
}

TEST(LinuxPort, PumpCountsLockstepTicksAndTheInnerTickTakesOneAtItsTime) {
  Board b("");
  ASSERT_EQ(b.boot(), joint::ConfigError::kOk);
  std::vector<std::string> refused;
  b.port->on_refused([&](const proto::CanFrame& f, uint64_t now_us) {
    refused.push_back(std::to_string(proto::command_of(f.id)) + "@" + std::to_string(now_us));
  });
  proto::LockstepTick t;
  for (uint32_t k = 1; k <= 2; ++k) {
    t.sequence = k;
    t.time_us = 1000 * k;
    proto::CanFrame f;
    ASSERT_EQ(proto::encode(kNode, t, &f), proto::EncodeStatus::kOk);
    ASSERT_EQ(b.sim.send(f, 0), hal::CanStatus::kOk);
  }
  proto::ArmRequest arm;  // refused: no sensor has come yet
  arm.action = proto::ArmAction::kArm;
  proto::CanFrame f;
  ASSERT_EQ(proto::encode(kNode, arm, &f), proto::EncodeStatus::kOk);
  ASSERT_EQ(b.op.send(f, 0), hal::CanStatus::kOk);
  b.port->pump();
  EXPECT_EQ(b.port->lockstep_ticks_queued(), 2);
  EXPECT_EQ(b.port->counters().plant_received, 2u);
  EXPECT_EQ(b.port->counters().system_received, 1u);
  b.app->inner_tick();
  EXPECT_EQ(b.app->last_tick_us(), 1000u);  // the first tick's time, the second waits
  EXPECT_EQ(b.port->lockstep_ticks_queued(), 1);
  b.app->inner_tick();
  EXPECT_EQ(b.app->last_tick_us(), 2000u);
  EXPECT_EQ(b.port->lockstep_ticks_queued(), 0);
  EXPECT_EQ(b.app->stats().lockstep_ticks, 2u);
  ASSERT_EQ(refused.size(), 1u);
  EXPECT_EQ(refused[0], std::to_string(proto::ArmRequest::kCommand) + "@1000");
  // The valve commands went out on the plant bus, one per tick.
  int valves = 0;
  while (b.sim.receive(&f, nullptr, 0) == hal::CanStatus::kOk) {
    if (proto::command_of(f.id) == proto::ValveCommand::kCommand) ++valves;
  }
  EXPECT_EQ(valves, 2);
}

}  // namespace
