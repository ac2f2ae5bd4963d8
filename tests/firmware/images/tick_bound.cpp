// fw_tick_bound: the inner tick's bound with operator frames on the heaviest tick, on the Cortex-M4F (mps2_an386
// under -icount shift=0). JointApp (the firmware's, split schedule, default configuration) on an in-memory port
// whose counter is the instruction counter; the MPC context runs after every tick that posted a request, as
// PendSV would. The joint is armed in the mpc mode at rest (bladders that follow their valves), then:
//   quiet    kPhaseTicks ticks without operator frames
//   pair     an operator heartbeat and a setpoint before every tick (so they also meet the ticks where the
//            joint's heartbeat, a telemetry pair and an MPC request fall together)
//   burst    8 frames before every tick (what the bus carries in 1 ms) into a 32-frame receive ring that drops
//            when full: JointApp handles kMaxSystemFramesPerTick of them a tick
// and prints, per phase, the worst and mean tick (JointApp's own measure, AppStats) and the events of the worst
// (TickEvent bits: 92 = MPC requested + heartbeat + telemetry + lockstep) as "<label> <value>", then the
// per-call cost of an operator frame and its pieces (frame.*: decode, JointNode::on_system_frame with the answer
// taken off the node's queue, JointController::set_setpoint, the ack's encode; telemetry.encode_state). Ends with "tick_bound PASS" when every phase's worst tick
// is within kTickBudget and nothing was lost that the ring held, "tick_bound FAIL" otherwise.
// Run: /usr/bin/python3 tools/qemu/run_image.py build/firmware/images/fw_tick_bound.elf
#include <cstdint>

#include "softjoint/protocol/messages.hpp"
#include "softjoint_fw/app/joint_app.hpp"
#include "softjoint_fw/instruction_counter.hpp"
#include "softjoint_fw/semihosting.hpp"

namespace {

using namespace softjoint;
namespace proto = protocol;
using fw::app::BoardPort;

constexpr uint32_t kTickBudget = 10000;  // M4F instructions (issue 11: the inner tick <= 10 k)
constexpr int kPhaseTicks = 1500;        // 1.5 s: five rounds of the 300 ms coincidence
constexpr uint8_t kNode = 1;

// A bounded FIFO of frames, like a board's receive ring: drops (and counts) what does not fit.
class Ring {
 public:
  bool push(const proto::CanFrame& f) {
    if (count_ == kCapacity) {
      ++dropped;
      return false;
    }
    frames_[(head_ + count_) % kCapacity] = f;
    ++count_;
    return true;
  }
  bool pop(proto::CanFrame* f) {
    if (count_ == 0) return false;
    *f = frames_[head_];
    head_ = (head_ + 1) % kCapacity;
    --count_;
    return true;
  }
  uint32_t dropped = 0;

 private:
  static constexpr uint32_t kCapacity = 32;
  proto::CanFrame frames_[kCapacity];
  uint32_t head_ = 0, count_ = 0;
};

class IcountPort final : public BoardPort {
 public:
  uint64_t now_us() override { return now; }
  void read_sensors(fw::app::SensorReadings* r) override { *r = sensors; }
  void write_valves(const float command[2]) override {
    valve[0] = command[0];
    valve[1] = command[1];
  }
  bool receive_system_frame(proto::CanFrame* f) override { return rx.pop(f); }
  bool send_system_frame(const proto::CanFrame&) override {
    ++sent;
    return true;
  }
  bool receive_plant_frame(proto::CanFrame* f) override { return plant_rx.pop(f); }
  bool send_plant_frame(const proto::CanFrame&) override { return true; }
  void request_mpc() override { mpc_requested = true; }
  void kick_watchdog() override {}
  fw::app::StoredRecord load_parameters(fw::app::ParameterRecord*) override { return fw::app::StoredRecord::kNone; }
  bool store_parameters(const fw::app::ParameterRecord&) override { return true; }
  void system_frame_handled(const proto::CanFrame&, joint::FrameOutcome outcome, uint64_t) override {
    ++handled;
    if (outcome != joint::FrameOutcome::kAccepted) ++refused;
  }
  uint32_t work_counter() override { return fw::icount::ticks(); }
  uint32_t work_per_count() override { return fw::icount::instructions_per_tick(); }
  uint32_t work_per_second() override { return 1000000000u; }

  uint64_t now = 0;
  fw::app::SensorReadings sensors;
  float valve[2] = {0.0f, 0.0f};
  Ring rx, plant_rx;
  uint32_t sent = 0, handled = 0, refused = 0;
  bool mpc_requested = false;
};

IcountPort g_port;
joint::JointController g_controller;  // static: it holds the MPC's matrices
fw::app::JointApp g_app(&g_port, &g_controller);
joint::JointController g_probe_controller;
joint::JointNode g_probe_node(&g_probe_controller);
volatile uint32_t g_sink = 0;

template <typename M>
proto::CanFrame frame_of(const M& m) {
  proto::CanFrame f;
  proto::encode(kNode, m, &f);
  return f;
}

proto::CanFrame setpoint_frame(float goal_rad) {
  proto::Setpoint s;
  s.theta_goal_rad = goal_rad;
  s.stiffness_pressure_kPa = 68.95f;
  return frame_of(s);
}

// One tick of the board as in the processor-in-the-loop run: the plant's samples and its lockstep tick as plant
// I/O frames. Bladders that follow their valves (filling towards the supply, venting towards 0 kPa, 1 kPa per
// tick at full command 200 kPa from either) and a sensor noise of +-0.1 kPa, so the plant monitor sees healthy
// valves and live sensors; the joint at rest at 0 rad. Then the MPC context if the tick asked for it.
constexpr float kSupply_kPa = 250.0f;
float g_bladder_kPa[2] = {20.0f, 20.0f};
uint32_t g_noise = 1;
uint32_t g_sequence = 0;

void board_tick() {
  proto::PressureSample pressure;
  float* const sample[2] = {&pressure.pressure_0_kPa, &pressure.pressure_1_kPa};
  for (int i = 0; i < 2; ++i) {
    const float p = g_bladder_kPa[i];
    const float u = g_port.valve[i];
    g_bladder_kPa[i] = p + 0.005f * u * (u > 0.0f ? kSupply_kPa - p : p);
    g_noise = g_noise * 1664525u + 1013904223u;
    *sample[i] = g_bladder_kPa[i] + 0.2f * (static_cast<float>(g_noise >> 8) / 16777216.0f - 0.5f);
  }
  g_port.now += 1000;
  proto::ImuAccel accel;
  accel.accel_y_m_per_s2 = 9.80665f;
  proto::LockstepTick tick;
  tick.sequence = g_sequence++;
  tick.time_us = static_cast<uint32_t>(g_port.now);
  g_port.plant_rx.push(frame_of(pressure));
  g_port.plant_rx.push(frame_of(accel));
  g_port.plant_rx.push(frame_of(proto::ImuGyro{}));
  g_port.plant_rx.push(frame_of(tick));
  g_app.inner_tick();
  if (g_port.mpc_requested) {
    g_port.mpc_requested = false;
    g_app.mpc_work();
  }
}

struct PhaseResult {
  uint32_t worst = 0;
  uint64_t total = 0;
  uint32_t worst_events = 0;
  uint32_t worst_frames = 0;
  bool closed_loop = false;  // all along
};

// Runs kPhaseTicks ticks, `frames` operator frames queued before each (0: the operator's heartbeat every 100
// ticks, as in table1, so the joint stays armed); measures each tick as JointApp does.
PhaseResult run_phase(int frames) {
  PhaseResult r;
  r.closed_loop = true;
  uint8_t counter = 0;
  for (int k = 0; k < kPhaseTicks; ++k) {
    if (frames == 0 && k % 100 == 99) g_port.rx.push(frame_of(proto::OperatorHeartbeat{}));
    for (int i = 0; i < frames; ++i) {
      if (i % 2 == 0) {
        proto::OperatorHeartbeat hb;
        hb.counter = counter++;
        g_port.rx.push(frame_of(hb));
      } else {
        g_port.rx.push(setpoint_frame(0.0f));
      }
    }
    const uint64_t total_before = g_app.stats().tick_work_total;
    board_tick();
    const uint32_t work = static_cast<uint32_t>(g_app.stats().tick_work_total - total_before);
    r.total += work;
    if (work > r.worst) {
      r.worst = work;
      // The profile of this tick, when JointApp kept it among its longest.
      for (const fw::app::TickProfile& w : g_app.stats().worst_ticks) {
        if (w.tick == g_app.stats().ticks - 1 && w.work == work) {
          r.worst_events = w.events;
          r.worst_frames = w.system_frames;
        }
      }
    }
    r.closed_loop = r.closed_loop && g_app.node().controller().status().state == joint::JointState::kClosedLoop;
  }
  return r;
}

void print_phase(fw::Printer& out, const char* name, const PhaseResult& r) {
  char label[48];
  const auto put = [&](const char* field, uint64_t v) {
    std::size_t n = 0;
    for (const char* p = name; *p != '\0'; ++p) label[n++] = *p;
    for (const char* p = field; *p != '\0'; ++p) label[n++] = *p;
    label[n] = '\0';
    out.value(label, v);
  };
  put(".tick_max", r.worst);
  put(".tick_mean", r.total / kPhaseTicks);
  put(".worst_events", r.worst_events);
  put(".worst_system_frames", r.worst_frames);
  put(".closed_loop", r.closed_loop ? 1 : 0);
}

constexpr uint32_t kRepeats = 100;

// Average instructions of f() over kRepeats calls.
template <typename F>
uint64_t per_call(F&& f) {
  f();
  const uint64_t total = fw::icount::count([&] {
    for (uint32_t i = 0; i < kRepeats; ++i) f();
  });
  return total / kRepeats;
}

void drain_probe_tx() {
  proto::CanFrame f;
  while (g_probe_node.pop_tx(&f)) g_sink = g_sink + f.dlc;
}

// The pieces of an operator frame, on a node of its own (armed in the mpc mode).
void probe_frame_costs(fw::Printer& out) {
  g_probe_node.boot(joint::ControllerConfig{}, joint::JointNodeSettings{});
  uint64_t now_us = 1000000;
  proto::ArmRequest arm;
  arm.action = proto::ArmAction::kArm;
  proto::SetMode mode;
  mode.mode = proto::ControlMode::kMpc;
  g_probe_node.on_system_frame(frame_of(arm), now_us);
  g_probe_node.on_system_frame(frame_of(mode), now_us);
  drain_probe_tx();
  const proto::CanFrame setpoint = setpoint_frame(0.5f);
  const proto::CanFrame heartbeat = frame_of(proto::OperatorHeartbeat{});
  out.value("frame.decode_setpoint", per_call([&] {
    proto::Message m;
    g_sink = g_sink + static_cast<uint32_t>(proto::decode(setpoint, proto::kAnyNode, &m));
  }));
  out.value("frame.setpoint_handled", per_call([&] {
    g_sink = g_sink + static_cast<uint32_t>(g_probe_node.on_system_frame(setpoint, now_us));
    drain_probe_tx();
  }));
  out.value("frame.heartbeat_handled", per_call([&] {
    g_sink = g_sink + static_cast<uint32_t>(g_probe_node.on_system_frame(heartbeat, now_us));
    drain_probe_tx();
  }));
  out.value("frame.set_setpoint", per_call([&] {
    g_sink = g_sink + static_cast<uint32_t>(g_probe_controller.set_setpoint(0.5f, 68.95f, now_us));
  }));
  proto::CommandAck ack;
  ack.command = proto::Setpoint::kCommand;
  out.value("frame.encode_ack", per_call([&] {
    proto::CanFrame f;
    g_sink = g_sink + static_cast<uint32_t>(proto::encode(kNode, ack, &f));
  }));
  proto::TelemetryState state;
  state.theta_rad = 0.5f;
  state.thetadot_rad_per_s = -1.25f;
  state.pressure_0_kPa = 40.0f;
  state.pressure_1_kPa = 60.0f;
  out.value("telemetry.encode_state", per_call([&] {
    proto::CanFrame f;
    g_sink = g_sink + static_cast<uint32_t>(proto::encode(kNode, state, &f));
  }));
}

}  // namespace

int main() {
  fw::semihosting::ConsolePrinter out;
  fw::icount::start();
  out.value("max_system_frames_per_tick", fw::app::kMaxSystemFramesPerTick);
  if (g_app.boot(joint::ControllerConfig{}, joint::JointNodeSettings{}) != joint::ConfigError::kOk) {
    out.line("tick_bound FAIL boot");
    return 1;
  }
  for (int k = 0; k < 100; ++k) board_tick();
  proto::ArmRequest arm;
  arm.action = proto::ArmAction::kArm;
  proto::SetMode mode;
  mode.mode = proto::ControlMode::kMpc;
  g_port.rx.push(frame_of(arm));
  g_port.rx.push(frame_of(mode));
  g_port.rx.push(setpoint_frame(0.0f));
  for (int k = 0; k < 500; ++k) {
    if (k % 100 == 99) g_port.rx.push(frame_of(proto::OperatorHeartbeat{}));  // the operator is alive
    board_tick();
  }
  const bool closed_loop = g_app.node().controller().status().state == joint::JointState::kClosedLoop;
  out.value("closed_loop", static_cast<uint32_t>(closed_loop ? 1 : 0));

  const PhaseResult quiet = run_phase(0);
  const uint32_t handled0 = g_port.handled;
  const PhaseResult pair = run_phase(2);
  const uint32_t pair_handled = g_port.handled - handled0;
  const uint32_t handled1 = g_port.handled;
  const PhaseResult burst = run_phase(8);
  const uint32_t burst_handled = g_port.handled - handled1;
  out.value("state_at_end", static_cast<uint32_t>(g_app.node().controller().status().state));
  out.hex("latched_faults", g_app.node().controller().status().latched_faults);
  print_phase(out, "quiet", quiet);
  print_phase(out, "pair", pair);
  print_phase(out, "burst", burst);
  out.value("pair.frames_handled", pair_handled);
  out.value("burst.frames_handled", burst_handled);
  out.value("burst.ring_dropped", g_port.rx.dropped);
  out.value("frames_refused", g_port.refused);
  out.value("mpc_solves", g_app.stats().mpc_work.count());
  out.value("mpc_overruns", g_app.stats().mpc_overruns);
  probe_frame_costs(out);

  const bool ok = closed_loop && quiet.closed_loop && pair.closed_loop && burst.closed_loop && quiet.worst <= kTickBudget && pair.worst <= kTickBudget &&
                  burst.worst <= kTickBudget && pair_handled == 2u * kPhaseTicks &&
                  burst_handled == fw::app::kMaxSystemFramesPerTick * kPhaseTicks && g_port.refused == 0;
  out.line(ok ? "tick_bound PASS" : "tick_bound FAIL");
  return ok ? 0 : 1;
}
