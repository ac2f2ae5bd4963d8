// libFuzzer target: a JointNode (with its JointController) fed a fuzzer-chosen sequence of operator commands,
// raw system and plant frames, sensor samples and ticks at fuzzer-chosen times, with the invariants checked after
// every step:
//   - valve commands finite and in [-1, 1]; the valve_command frame encodes;
//   - a latched fault means the safe state (vent; hold for MPC trouble alone), and latched bits clear only through
//     an accepted clear_faults;
//   - the configuration (every table parameter) changes only while disarmed, and stays within FirmwareLimits;
//   - the goal and the stiffness pressure lie within the limits in force, and so do the desired pressures while a
//     mode (or the hold of MPC trouble) drives the loops;
//   - every frame the node sends decodes.
// Speed: the node runs the firmware's split tick (tick_split); the MPC is requested every 20th tick (the longest
// period configure() accepts) and every 4th request is solved, its iterations capped at 2 (both solvers), the
// result handed to the next tick (the board's latency); the others stay unanswered, as while a slow solve still
// runs on the board. An iteration-capped result takes the same path through the controller as a converged one
// (usable, applied, counted), so the node's logic is exercised at a small fraction of the cost of the tuned
// solve under ASan; the solvers' numerics have their own tests (tests/unit/mpc, tests/unit/baseline).
// Work per input is bounded so that the target runs at thousands of inputs a second: at most kMaxTicksPerInput
// ticks (the harness's configuration has a 100 ms command timeout, the table's range allows it, so a timeout fits
// in an input) and at most kMaxParamSetsPerInput parameter sets (each accepted one rebuilds the MPC in
// configure(), ~1 ms under ASan; further set requests go out as gets). The fuzz preset also leaves the solvers'
// numerics without coverage instrumentation (coverage_ignorelist.txt). None of this changes a checked invariant.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "../unit/joint/linear_test_plant.hpp"
#include "fuzz_check.hpp"
#include "softjoint/joint/firmware_limits.hpp"
#include "softjoint/joint/joint_node.hpp"
#include "softjoint/joint/parameter_table.hpp"

namespace sj = softjoint;
namespace proto = softjoint::protocol;
using sj::joint::ControlMode;
using sj::joint::JointState;

namespace {

constexpr uint8_t kNode = 5;
constexpr int kMaxTicksPerInput = 150;     // more than the harness's 100 ms command timeout
constexpr int kMaxParamSetsPerInput = 2;
constexpr std::size_t kMaxParams = 128;  // above sj::joint::parameter_count() (checked at start-up)   // enough for "set a limit, then arm" (defects 1, 2, 6)
constexpr int kOperatorHeartbeatTicks = 50;  // the harness's operator heartbeat, within the command timeout

// Reads the fuzzer's bytes; past the end everything is 0.
class Bytes {
 public:
  Bytes(const uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool empty() const { return at_ >= size_; }
  uint8_t u8() { return at_ < size_ ? data_[at_++] : 0; }
  uint16_t u16() { return static_cast<uint16_t>(u8() | (u8() << 8)); }
  uint32_t u32() { return static_cast<uint32_t>(u16()) | (static_cast<uint32_t>(u16()) << 16); }
  float raw_float() {
    const uint32_t bits = u32();
    float f = 0.0f;
    std::memcpy(&f, &bits, sizeof f);
    return f;
  }
  // Mostly a value in [lo, hi], sometimes any float (NaN, inf, huge).
  float value(float lo, float hi) {
    const uint8_t how = u8();
    if (how < 8) return raw_float();
    return lo + (hi - lo) * static_cast<float>(u16()) / 65535.0f;
  }

 private:
  const uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
};

// The controller and node at fixed addresses: every input starts from a copy of the booted pair (boot runs
// configure(), which builds the MPC and costs more than a whole input), and the copied node's controller pointer
// stays right because the copy lands where the original lived.
sj::joint::JointController g_controller;
sj::joint::JointNode g_node{&g_controller};

struct Harness {
  sj::joint::JointController& controller = g_controller;
  sj::joint::JointNode& node = g_node;
  sj::joint::test::LinearTestPlant plant;
  uint64_t now_us = 1000000;
  int ticks = 0;
  uint32_t requests = 0;
  sj::joint::MpcResult result;
  bool result_pending = false;
  bool operator_present = true;
  uint32_t frames_given = 0;
  bool reset_attempted = false;  // a clear_faults was given in this step
  int param_sets = 0;

  static sj::joint::ControllerConfig config() {
    sj::joint::ControllerConfig c;
    c.joint.stiffness_Nm_per_rad = 25.0;
    c.mpc_period_ticks = 20;
    c.supervisor.command_timeout_s = 0.1f;
    c.mpc_settings.max_iterations = 2;
    c.baseline_settings.max_iterations = 2;
    return c;
  }
  void boot() {
    static const auto* booted = [] {
      sj::joint::JointNodeSettings settings;
      settings.node_id = kNode;
      settings.telemetry_rate_hz = 100;
      SJ_FUZZ_CHECK(g_node.boot(config(), settings) == sj::joint::ConfigError::kOk);
      struct Booted {
        sj::joint::JointController controller;
        sj::joint::JointNode node;
      };
      return new Booted{g_controller, g_node};
    }();
    g_controller = booted->controller;
    g_node = booted->node;
    plant.joint = config().joint;
  }

  template <typename M>
  void system(const M& message) {
    proto::CanFrame f;
    if (proto::encode(node.settings().node_id, message, &f) != proto::EncodeStatus::kOk) return;
    system_frame(f);
  }
  void system_frame(const proto::CanFrame& f) {
    ++frames_given;
    node.on_system_frame(f, now_us);
  }
  template <typename M>
  void plant_message(const M& message) {
    proto::CanFrame f;
    if (proto::encode(node.settings().node_id, message, &f) != proto::EncodeStatus::kOk) return;
    ++frames_given;
    node.on_plant_frame(f);
  }
  void sensors_from_plant(bool pressure, bool imu) {
    const sj::joint::TickInputs s = plant.sense(now_us);
    if (pressure) {
      proto::PressureSample p;
      p.pressure_0_kPa = s.pressure_kPa[0];
      p.pressure_1_kPa = s.pressure_kPa[1];
      plant_message(p);
    }
    if (imu) {
      proto::ImuAccel a;
      a.accel_x_m_per_s2 = s.imu.accel_x_m_per_s2;
      a.accel_y_m_per_s2 = s.imu.accel_y_m_per_s2;
      plant_message(a);
      proto::ImuGyro g;
      g.gyro_z_rad_per_s = s.imu.gyro_z_rad_per_s;
      plant_message(g);
    }
  }
  void tick() {
    ++ticks;
    const uint32_t refused_before = controller.status().refused_ticks;
    sj::joint::MpcRequest request;
    const sj::joint::TickOutputs out =
        node.tick_split(node.take_tick_inputs(now_us), result_pending ? &result : nullptr, &request);
    result_pending = false;
    if (out.mpc_requested && requests++ % 4 == 0) {
      result = controller.solve_mpc_step(request);
      result_pending = true;
    }
    check_outputs(out, controller.status().refused_ticks != refused_before);
    plant.step(out.valve_command, 1e-3);
  }

  static proto::CanFrame raw_frame(Bytes& in) {
    proto::CanFrame f;
    f.id = in.u16() & 0xFFFu;
    f.dlc = in.u8() & 0x0Fu;
    for (uint8_t& b : f.data) b = in.u8();
    return f;
  }

  void operator_command(Bytes& in) {
    switch (in.u8() % 10) {
      case 0: {
        proto::ArmRequest a;
        a.action = static_cast<proto::ArmAction>(in.u8() % 3);
        if (a.action == proto::ArmAction::kClearFaults) reset_attempted = true;
        system(a);
        break;
      }
      case 1: {
        proto::SetMode m;
        m.mode = static_cast<proto::ControlMode>(in.u8() % 5);
        system(m);
        break;
      }
      case 2: {
        proto::Setpoint s;
        s.theta_goal_rad = in.value(-3.1416f, 3.1416f);
        s.stiffness_pressure_kPa = in.value(0.0f, 300.0f);
        system(s);
        break;
      }
      case 3: {
        proto::DirectPressure d;
        d.pressure_d0_kPa = in.value(0.0f, 300.0f);
        d.pressure_d1_kPa = in.value(0.0f, 300.0f);
        system(d);
        break;
      }
      case 4: system(proto::OperatorHeartbeat{}); break;
      case 5: system(proto::EmergencyStop{}); break;
      case 6: system(proto::VersionRequest{}); break;
      default: {
        proto::ParamRequest r;
        r.op = in.u8() & 1u ? proto::ParamOp::kSet : proto::ParamOp::kGet;
        if (r.op == proto::ParamOp::kSet && param_sets++ >= kMaxParamSetsPerInput) r.op = proto::ParamOp::kGet;
        const uint8_t which = in.u8();
        const sj::joint::ParameterDef& info = sj::joint::parameters()[which % sj::joint::parameter_count()];
        r.param_id = which >= 240 ? in.u16() : info.bus_id;
        r.value = in.value(static_cast<float>(info.min), static_cast<float>(info.max));
        system(r);
        break;
      }
    }
  }

  // One time step: usually the inner period, sometimes none, back, a jump or anything.
  void advance_time(Bytes& in, uint8_t how) {
    switch (how) {
      case 0: now_us += 0; break;
      case 1: now_us = now_us > 2000 ? now_us - 2000 : 0; break;
      case 2: now_us += 50000; break;
      case 3: now_us += in.u16(); break;
      case 4: {
        const uint16_t back = in.u16();
        now_us = now_us > back ? now_us - back : 0;
        break;
      }
      default: now_us += 1000; break;
    }
  }

  void step(Bytes& in) {
    reset_attempted = false;
    const bool armed_before = controller.state_machine().armed();
    float params_before[kMaxParams];
    read_params(params_before);
    const uint16_t latched_before = controller.state_machine().latched_faults();

    const uint8_t op = in.u8();
    switch (op % 8) {
      case 0:
      case 1: operator_command(in); break;
      case 2: system_frame(raw_frame(in)); break;
      case 3: {
        ++frames_given;
        node.on_plant_frame(raw_frame(in));
        break;
      }
      case 4: {
        proto::PressureSample p;
        p.pressure_0_kPa = in.value(-20.0f, 220.0f);
        p.pressure_1_kPa = in.value(-20.0f, 220.0f);
        plant_message(p);
        proto::ImuGyro g;
        g.gyro_z_rad_per_s = in.value(-40.0f, 40.0f);
        plant_message(g);
        break;
      }
      case 5: {
        const uint8_t b = in.u8();
        if (b & 2u) operator_present = !operator_present;  // the harness's operator heartbeat
        node.report_loop_timing(in.value(0.0f, 0.01f), (b & 1u) != 0);
        break;
      }
      default: {
        // A burst of ticks: bits 0-2 the time step of the first, bit 3/4 drop the pressure / IMU samples, the rest
        // the count (1..7, or 32 for the top value, to get far into a closed-loop run with few bytes).
        const uint8_t b = in.u8();
        const int count = (b >> 5) == 7 ? 32 : 1 + (b >> 5);
        for (int k = 0; k < count && ticks < kMaxTicksPerInput; ++k) {
          advance_time(in, k == 0 ? static_cast<uint8_t>(b & 7u) : 7u);
          if (operator_present && ticks % kOperatorHeartbeatTicks == kOperatorHeartbeatTicks - 1) {
            system(proto::OperatorHeartbeat{});
          }
          sensors_from_plant((b & 8u) == 0, (b & 16u) == 0);
          tick();
          drain();
        }
        break;
      }
    }
    drain();
    check_state(armed_before, params_before, latched_before);
  }

  void read_params(float* out) const {
    SJ_FUZZ_CHECK(sj::joint::parameter_count() <= kMaxParams);
    for (std::size_t i = 0; i < sj::joint::parameter_count(); ++i) {
      out[i] = 0.0f;
      node.get_param(sj::joint::parameters()[i].bus_id, &out[i]);
    }
  }

  void drain() {
    proto::CanFrame f;
    while (node.pop_tx(&f)) {
      proto::Message m;
      SJ_FUZZ_CHECK(proto::decode(f, &m) == proto::DecodeStatus::kOk);
    }
  }

  // refused: the tick was refused for its time and repeated the previous tick's outputs (computed in the state
  // before, so the mode's limits need not apply to them).
  void check_outputs(const sj::joint::TickOutputs& out, bool refused) const {
    for (float v : out.valve_command) SJ_FUZZ_CHECK(std::isfinite(v) && v >= -1.0f && v <= 1.0f);
    proto::CanFrame f;
    SJ_FUZZ_CHECK(node.valve_command_frame(out, &f));
    const sj::joint::ControllerStatus& s = controller.status();
    if (s.latched_faults != 0) {
      SJ_FUZZ_CHECK(s.state == JointState::kFault);
      if (s.latched_faults != sj::joint::kFaultMpcTrouble) {
        SJ_FUZZ_CHECK(out.valve_command[0] == -1.0f && out.valve_command[1] == -1.0f);
      }
    }
    if (s.state != JointState::kClosedLoop && s.state != JointState::kFault) {
      SJ_FUZZ_CHECK(out.valve_command[0] == -1.0f && out.valve_command[1] == -1.0f);  // boot, idle, armed vent
    }
    const auto& l = controller.config().mpc_limits;
    const bool drives = !refused && (s.state == JointState::kClosedLoop ||
                                     (s.state == JointState::kFault && s.latched_faults == sj::joint::kFaultMpcTrouble));
    if (drives) {
      // The MPC's pressure limits are hard at every iteration, to its float tolerance.
      const double eps = 1e-3 * (l.pressure_max_kPa - l.pressure_min_kPa) + 1e-3;
      for (float p : out.desired_pressure_kPa) {
        SJ_FUZZ_CHECK(std::isfinite(p));
        SJ_FUZZ_CHECK(static_cast<double>(p) >= l.pressure_min_kPa - eps);
        SJ_FUZZ_CHECK(static_cast<double>(p) <= l.pressure_max_kPa + eps);
      }
    }
  }

  void check_state(bool armed_before, const float* params_before, uint16_t latched_before) const {
    const sj::joint::ControllerStatus& s = controller.status();
    const sj::joint::ControllerConfig& c = controller.config();
    // Latched bits go only through an accepted clear_faults, and then all of them.
    const uint16_t latched = controller.state_machine().latched_faults();
    if ((latched_before & ~latched) != 0) {
      SJ_FUZZ_CHECK(reset_attempted);
      SJ_FUZZ_CHECK(latched == 0);
    }
    // Configuration only while disarmed.
    float params_after[kMaxParams];
    read_params(params_after);
    for (std::size_t i = 0; i < sj::joint::parameter_count(); ++i) {
      const bool same = params_after[i] == params_before[i] ||
                        (std::isnan(params_after[i]) && std::isnan(params_before[i]));
      if (!same) SJ_FUZZ_CHECK(!armed_before);
    }
    // Within the firmware's limits.
    using L = sj::joint::FirmwareLimits;
    SJ_FUZZ_CHECK(c.mpc_limits.pressure_min_kPa >= 0.0);
    SJ_FUZZ_CHECK(c.mpc_limits.pressure_max_kPa <= static_cast<double>(L::kMaxPressure_kPa));
    SJ_FUZZ_CHECK(c.mpc_limits.theta_min_rad >= -static_cast<double>(L::kMaxAbsAngle_rad));
    SJ_FUZZ_CHECK(c.mpc_limits.theta_max_rad <= static_cast<double>(L::kMaxAbsAngle_rad));
    SJ_FUZZ_CHECK(c.stiffness_limits.pressure_max_kPa <= static_cast<double>(L::kMaxPressure_kPa));
    SJ_FUZZ_CHECK(sj::joint::validate(c.supervisor) == sj::joint::SupervisorParamsStatus::kOk);
    // The operator's references within the limits in force.
    const double goal = static_cast<double>(s.theta_goal_rad);
    const double ps = static_cast<double>(s.stiffness_pressure_kPa);
    if (s.state != JointState::kBoot) {
      SJ_FUZZ_CHECK(goal >= c.mpc_limits.theta_min_rad - 1e-6 && goal <= c.mpc_limits.theta_max_rad + 1e-6);
      SJ_FUZZ_CHECK(ps >= c.stiffness_limits.stiffness_pressure_min_kPa - 1e-4 &&
                    ps <= c.stiffness_limits.stiffness_pressure_max_kPa + 1e-4);
    }
    SJ_FUZZ_CHECK(node.counters().frames_received == frames_given);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  Harness h;
  h.boot();
  Bytes in(data, size);
  while (!in.empty() && h.ticks < kMaxTicksPerInput) h.step(in);
  return 0;
}
