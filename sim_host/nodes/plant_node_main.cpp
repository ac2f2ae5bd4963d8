// softjoint_plant_node: the sim_host plant on the bus. It plays a scenario as the operator would (system bus)
// and stands in for the board's wiring (plant I/O bus).
//
//   lockstep (default): closed_loop::run_lockstep() with a BusControllerEndpoint -- per tick the operator
//     frames on the system bus, the sensor frames and a lockstep_tick on the plant bus, then it waits for the
//     controller's valve_command. Deterministic; as fast as the two processes can go.
//   --realtime: the plant advances 1 ms per CLOCK_MONOTONIC millisecond and uses the latest valve_command;
//     nothing waits for the controller (for the supervisor tests and the jitter measurement).
//
// Writes OUT/<scenario>_<variant>.csv (closed_loop's CSV) and, for step scenarios, OUT/<scenario>_<variant>.json
// (the variant's table1 summary object). With --controller-trace the controller node's trace is merged first,
// so the CSV's controller columns are exact.

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bus_endpoint.hpp"
#include "slcan_link.hpp"
#include "controller_trace.hpp"
#include "exact_log.hpp"
#include "operator_frames.hpp"
#include "run_log_file.hpp"
#include "plant_params.hpp"
#include "runner.hpp"
#include "scenarios.hpp"
#include "sensor_inputs.hpp"
#include "softjoint/hal/linux/monotonic_clock.hpp"
#include "softjoint/hal/linux/socketcan_bus.hpp"
#include "softjoint/joint/joint_state.hpp"
#include "softjoint/protocol/messages.hpp"
#include "table1_summary.hpp"

namespace {

using namespace softjoint;
namespace proto = protocol;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct Options {
  bool realtime = false;
  std::string scenario = "table1";
  std::string mode = "mpc4";
  std::string variant;
  double duration_s = -1.0;
  std::string system_if = "vcan0";
  std::string plant_if = "vcan1";
  int node = 1;
  std::string plant_file;
  std::vector<std::string> plant_sets;
  std::vector<std::string> faults;
  uint64_t seed = 1;
  std::string out_dir = ".";
  std::string controller_trace;
  std::string exact_log;
  std::string raw_log;  // write the log as it is and stop: softjoint_bus_finish makes the outputs (natively)
  int csv_decimation = 1;
  double progress_s = 0.0;
  double timeout_s = 10.0;
  bool operator_events = true;
  bool spin = false;
  std::string slcan;  // lockstep over one SLCAN stream (tcp:HOST:PORT, the emulated board) instead of SocketCAN
  bool pace = false;  // lockstep, but never ahead of the wall clock (an external operator's timeouts are wall time)
  bool help = false;
};

constexpr const char* kHelp =
    "usage: softjoint_plant_node [OPTION]...\n"
    "The simulated joint (sim_host/plant) on SocketCAN: it stands in for the board's wiring on the plant I/O bus\n"
    "(sensor frames, lockstep ticks, valve commands) and, unless --no-operator, plays a scenario's operator on the\n"
    "system bus. To drive the joint yourself: --scenario idle --no-operator --pace (what ./softjoint sim runs).\n"
    "\n"
    "  --lockstep          per tick: sensors + lockstep_tick, then wait for the valve_command (default;\n"
    "                      deterministic, as fast as the two processes go)\n"
    "  --realtime          advance 1 ms per CLOCK_MONOTONIC millisecond with the latest valve command\n"
    "  --pace              lockstep, never ahead of the wall clock (an outside operator's timeouts are wall\n"
    "                      time); the progress line says how far behind it is\n"
    "  --scenario NAME     table1 | fig6 | fig7 | fig8 | steps_short | idle (no operator events; default table1)\n"
    "  --mode M            the scenario's controller: mpc4 | mpc2 | hold | direct | a ControlMode number\n"
    "  --variant NAME      the name in the output files (default: the mode)\n"
    "  --duration S        simulated seconds (default: the scenario's; idle 10)\n"
    "  --no-operator       send no operator frames: the operator is someone else (cansend, ctl, a script)\n"
    "  --system IF         system bus interface (default vcan0)\n"
    "  --plant IF          plant I/O bus interface (default vcan1)\n"
    "  --slcan tcp:H:P     lockstep over one SLCAN stream (the emulated board) instead of SocketCAN\n"
    "  --node N            the joint's node id 1..55 (default 1)\n"
    "  --plant-file F      plant parameters (default sim_host/params/plant_nominal.ini)\n"
    "  --plant-set K=V     override one plant parameter (repeatable)\n"
    "  --fault SPEC        'TYPE CH START_S DUR_S MAG' sensor fault injection (repeatable; sim_host/plant/faults.hpp)\n"
    "  --seed N            plant noise seed (default 1)\n"
    "  --out DIR           output directory for SCENARIO_VARIANT.csv/.json (default .)\n"
    "  --controller-trace F  merge the controller node's --trace F into the log (exact controller columns)\n"
    "  --exact-log FILE    also write the log in hex floats\n"
    "  --raw-log FILE      write the raw log only (softjoint_bus_finish makes the outputs from it)\n"
    "  --csv-decimation N  every Nth row in the CSV (default 1)\n"
    "  --progress S        a progress line every S simulated seconds (default 0: none)\n"
    "  --timeout S         lockstep: fail when the controller does not answer a tick within S s (default 10)\n"
    "  --spin              lockstep: busy-wait on the sockets instead of poll()\n"
    "  -h, --help          this text\n"
    "SIGINT/SIGTERM end the run early; the logs of the run so far are written as at the end.\n";

int usage(bool asked = false) {
  std::fputs(kHelp, asked ? stdout : stderr);
  return asked ? 0 : 2;
}

bool parse(int argc, char** argv, Options* o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&](std::string* v) {
      if (i + 1 >= argc) return false;
      *v = argv[++i];
      return true;
    };
    std::string v;
    if (a == "--realtime") o->realtime = true;
    else if (a == "-h" || a == "--help") o->help = true;
    else if (a == "--lockstep") o->realtime = false;
    else if (a == "--no-operator") o->operator_events = false;
    else if (a == "--spin") o->spin = true;
    else if (a == "--pace") o->pace = true;
    else if (a == "--scenario" && next(&v)) o->scenario = v;
    else if (a == "--mode" && next(&v)) o->mode = v;
    else if (a == "--variant" && next(&v)) o->variant = v;
    else if (a == "--duration" && next(&v)) o->duration_s = std::atof(v.c_str());
    else if (a == "--system" && next(&v)) o->system_if = v;
    else if (a == "--plant" && next(&v)) o->plant_if = v;
    else if (a == "--slcan" && next(&v)) o->slcan = v;
    else if (a == "--node" && next(&v)) o->node = std::atoi(v.c_str());
    else if (a == "--plant-file" && next(&v)) o->plant_file = v;
    else if (a == "--plant-set" && next(&v)) o->plant_sets.push_back(v);
    else if (a == "--fault" && next(&v)) o->faults.push_back(v);
    else if (a == "--seed" && next(&v)) o->seed = std::strtoull(v.c_str(), nullptr, 10);
    else if (a == "--out" && next(&v)) o->out_dir = v;
    else if (a == "--controller-trace" && next(&v)) o->controller_trace = v;
    else if (a == "--exact-log" && next(&v)) o->exact_log = v;
    else if (a == "--raw-log" && next(&v)) o->raw_log = v;
    else if (a == "--csv-decimation" && next(&v)) o->csv_decimation = std::atoi(v.c_str());
    else if (a == "--progress" && next(&v)) o->progress_s = std::atof(v.c_str());
    else if (a == "--timeout" && next(&v)) o->timeout_s = std::atof(v.c_str());
    else return false;
  }
  return true;
}

uint8_t mode_number(const std::string& m) {
  if (m == "mpc4") return static_cast<uint8_t>(joint::ControlMode::kPositionStiffnessMpc);
  if (m == "mpc2") return static_cast<uint8_t>(joint::ControlMode::kBaselineMpc);
  if (m == "hold") return static_cast<uint8_t>(joint::ControlMode::kHoldPressures);
  if (m == "direct") return static_cast<uint8_t>(joint::ControlMode::kDirectPressure);
  return static_cast<uint8_t>(std::atoi(m.c_str()));
}

// Shows simulated time against wall time on stderr, every `every_s` of simulated time.
class ProgressEndpoint final : public closed_loop::ControllerEndpoint {
 public:
  // on_stop: called when a signal arrives (at a tick boundary); it writes the logs and ends the process.
  ProgressEndpoint(closed_loop::ControllerEndpoint* inner, double every_s, double total_s, const std::string& label,
                   bool pace, std::function<void(uint64_t now_us)> on_stop)
      : inner_(inner), every_us_(static_cast<uint64_t>(every_s * 1e6)), total_s_(total_s), label_(label),
        pace_(pace), on_stop_(std::move(on_stop)) {
    start_ns_ = clock_.now_ns();
  }
  joint::CommandStatus command(const closed_loop::OperatorEvent& e, uint64_t now_us) override {
    return inner_->command(e, now_us);
  }
  void operator_alive(uint64_t now_us) override { inner_->operator_alive(now_us); }
  joint::TickOutputs tick(const joint::TickInputs& in) override {
    if (g_stop) {
      // run_lockstep() has no way to stop early, and a paced run would otherwise go on to its duration: the
      // logs of the run so far are written here (the rows up to the previous tick) and the process ends.
      std::fprintf(stderr, "[plant %s] stopped by a signal at %.3f s simulated\n", label_.c_str(),
                   static_cast<double>(in.now_us) * 1e-6);
      on_stop_(in.now_us);
    }
    if (pace_) pace(in.now_us);
    const joint::TickOutputs out = inner_->tick(in);
    if (every_us_ > 0 && in.now_us % every_us_ == 0) {
      const double wall_s = static_cast<double>(clock_.now_ns() - start_ns_) * 1e-9;
      const double sim_s = static_cast<double>(in.now_us) * 1e-6;
      const joint::ControllerStatus st = inner_->status();
      char behind[96] = "";
      if (pace_) {
        std::snprintf(behind, sizeof behind, ", %.3f s behind the wall clock (at most %.3f s)", wall_s - sim_s,
                      static_cast<double>(max_behind_ns_) * 1e-9);
      }
      std::fprintf(stderr,
                   "[plant %s] %6.1f / %.1f s simulated, %6.1f s wall (%.2fx real time%s), state %s, goal %+.1f deg\n",
                   label_.c_str(), sim_s, total_s_, wall_s, wall_s > 0 ? sim_s / wall_s : 0.0, behind,
                   joint::to_string(st.state), static_cast<double>(st.theta_goal_rad) * 57.29577951308232);
    }
    return out;
  }
  joint::ControllerStatus status() const override { return inner_->status(); }

 private:
  closed_loop::ControllerEndpoint* inner_;
  uint64_t every_us_;
  double total_s_;
  std::string label_;
  // Never ahead of the wall clock, but a sleep only when more than kPaceSlack_ns ahead: a sleep per 1 ms tick
  // pays a wake-up latency per tick (milliseconds in an emulated VM, which held the pace at 0.13x real time);
  // a batch of ticks between sleeps keeps the average at the wall clock with a few ms of jitter.
  void pace(uint64_t now_us) {
    static constexpr int64_t kPaceSlack_ns = 4000000;
    const int64_t due_ns = start_ns_ + static_cast<int64_t>(now_us) * 1000;
    const int64_t ahead_ns = due_ns - clock_.now_ns();
    if (ahead_ns > kPaceSlack_ns) {
      hal::sleep_until_ns(due_ns);
    } else if (-ahead_ns > max_behind_ns_) {
      max_behind_ns_ = -ahead_ns;
    }
  }

  bool pace_;
  std::function<void(uint64_t)> on_stop_;
  hal::MonotonicClock clock_;
  int64_t start_ns_ = 0;
  int64_t max_behind_ns_ = 0;
};

// The real-time plant: no waiting for the controller, the latest valve command acts.
bool run_realtime(const Options& o, const closed_loop::Scenario& sc, const sim::PlantParams& params,
                  hal::SocketCanBus* system, hal::SocketCanBus* plant_bus, closed_loop::RunLog* log,
                  std::string* error) {
  const uint8_t node = static_cast<uint8_t>(o.node);
  auto plant = std::make_unique<sim::Plant>(params, sc.seed);
  hal::MonotonicClock clock;
  const int64_t start_ns = clock.now_ns();
  const uint64_t ticks = static_cast<uint64_t>(sc.duration_s * 1000.0 + 0.5);
  std::size_t next_op = 0, next_plant = 0;
  float valve[2] = {-1.0f, -1.0f};
  uint8_t hb_counter = 0;
  proto::CanFrame f;
  joint::ControllerStatus st;
  for (uint64_t k = 0; k < ticks && !g_stop; ++k) {
    const uint64_t now_us = (k + 1) * 1000u;
    hal::sleep_until_ns(start_ns + static_cast<int64_t>(now_us) * 1000);
    if (o.operator_events) {
      if (sc.heartbeat_period_ticks > 0 && (k + 1) % sc.heartbeat_period_ticks == 0) {
        proto::OperatorHeartbeat hb;
        hb.counter = hb_counter++;
        if (proto::encode(node, hb, &f) == proto::EncodeStatus::kOk) system->send(f, 0);
      }
      while (next_op < sc.operator_events.size() && sc.operator_events[next_op].at_us <= now_us) {
        if (nodes::operator_event_frame(sc.operator_events[next_op++], node, &f)) system->send(f, 0);
      }
    }
    while (next_plant < sc.plant_events.size() && sc.plant_events[next_plant].at_us <= now_us) {
      const closed_loop::PlantEvent& e = sc.plant_events[next_plant++];
      if (e.action == closed_loop::PlantAction::kExternalTorque) {
        plant->set_external_torque_Nm(e.torque_Nm);
      } else if (!plant->add_fault(e.fault, error)) {
        return false;
      }
    }
    while (plant_bus->receive(&f, nullptr, 0) == hal::CanStatus::kOk) {
      proto::ValveCommand v;
      if (proto::decode(f, node, &v) == proto::DecodeStatus::kOk) {
        valve[0] = v.valve_0;
        valve[1] = v.valve_1;
      }
    }
    plant->set_valve_commands(valve[0], valve[1]);
    plant->advance(0.001);
    const joint::TickInputs in = closed_loop::make_tick_inputs(plant->sample(), now_us);
    if (in.pressure_fresh) {
      proto::PressureSample p;
      p.pressure_0_kPa = in.pressure_kPa[0];
      p.pressure_1_kPa = in.pressure_kPa[1];
      if (proto::encode(node, p, &f) == proto::EncodeStatus::kOk) plant_bus->send(f, 0);
    }
    if (in.imu_fresh) {
      proto::ImuAccel a;
      a.accel_x_m_per_s2 = in.imu.accel_x_m_per_s2;
      a.accel_y_m_per_s2 = in.imu.accel_y_m_per_s2;
      if (proto::encode(node, a, &f) == proto::EncodeStatus::kOk) plant_bus->send(f, 0);
      proto::ImuGyro g;
      g.gyro_z_rad_per_s = in.imu.gyro_z_rad_per_s;
      if (proto::encode(node, g, &f) == proto::EncodeStatus::kOk) plant_bus->send(f, 0);
    }
    while (system->receive(&f, nullptr, 0) == hal::CanStatus::kOk) {
      proto::Message m;
      if (proto::decode(f, node, &m) != proto::DecodeStatus::kOk) continue;
      if (m.kind == proto::MessageKind::kHeartbeat) {
        st.state = static_cast<joint::JointState>(m.heartbeat.state);
        st.latched_faults = static_cast<uint16_t>(m.heartbeat.error_bits);
        st.mode = static_cast<joint::ControlMode>(m.heartbeat.mode);
      } else if (m.kind == proto::MessageKind::kSetpoint) {
        st.theta_goal_rad = m.setpoint.theta_goal_rad;
      }
    }
    const sim::PlantTruth truth = plant->truth();
    closed_loop::LogRow r;
    r.t_s = static_cast<double>(now_us) * 1e-6;
    r.theta_goal_rad = static_cast<double>(st.theta_goal_rad);
    r.theta_rad = truth.theta_rad;
    r.thetadot_rad_per_s = truth.thetadot_rad_per_s;
    r.pressure_kPa[0] = truth.pressure_Pa[0] * 1e-3;
    r.pressure_kPa[1] = truth.pressure_Pa[1] * 1e-3;
    r.valve_command[0] = static_cast<double>(valve[0]);
    r.valve_command[1] = static_cast<double>(valve[1]);
    r.external_torque_Nm = truth.external_torque_Nm;
    r.state = static_cast<int>(st.state);
    r.mode = static_cast<int>(st.mode);
    r.faults = st.latched_faults;
    log->rows.push_back(r);
  }
  return true;
}

// The run's outputs from its log: the raw log (--raw-log), or the merged trace, CSV, exact log and summary.
// stopped: a signal ended the run early (the controller's trace, if any, is longer than the log: not merged).
int write_outputs(const Options& o, const closed_loop::Scenario& sc, closed_loop::RunLog* log_ptr, bool stopped) {
  closed_loop::RunLog& log = *log_ptr;
  std::string error;
  hal::MonotonicClock clock;
  if (!o.raw_log.empty()) {
    // The trace merge, CSV, exact log and summary happen in softjoint_bus_finish, from this file.
    if (!nodes::write_run_log(log, o.raw_log, &error)) {
      std::fprintf(stderr, "softjoint_plant_node: %s\n", error.c_str());
      return 1;
    }
    return 0;
  }
  if (!o.controller_trace.empty() && stopped) {
    std::fprintf(stderr, "softjoint_plant_node: stopped early: the controller trace is not merged\n");
  } else if (!o.controller_trace.empty()) {
    // The controller flushes its trace when the bus goes quiet: retry until its last tick is in the file.
    nodes::Trace trace;
    bool merged = false;
    for (int attempt = 0; attempt < 100 && !merged; ++attempt) {
      if (attempt > 0) hal::sleep_until_ns(clock.now_ns() + 200000000);
      merged = nodes::read_trace(o.controller_trace, &trace, &error) && nodes::merge_trace(trace, &log, &error);
    }
    if (!merged) {
      std::fprintf(stderr, "softjoint_plant_node: %s\n", error.c_str());
      return 1;
    }
  }
  if (!experiments::make_directories(o.out_dir, &error)) {
    std::fprintf(stderr, "softjoint_plant_node: %s\n", error.c_str());
    return 1;
  }
  const std::string base = o.out_dir + "/" + sc.name + "_" + o.variant;
  if (!closed_loop::write_log_csv(log, base + ".csv", o.csv_decimation, &error)) {
    std::fprintf(stderr, "softjoint_plant_node: %s\n", error.c_str());
    return 1;
  }
  if (!o.exact_log.empty() && !nodes::write_exact_log(log, o.exact_log, &error)) {
    std::fprintf(stderr, "softjoint_plant_node: %s\n", error.c_str());
    return 1;
  }
  if (o.scenario == "table1" || o.scenario == "steps_short") {
    double first_step_s = closed_loop::first_step_time_s(closed_loop::table1_sequence());
    if (o.scenario == "steps_short") first_step_s = 2.0;  // builtin_scenario: initial hold 2 s
    std::ofstream json(base + ".json");
    json << nodes::table1_variant_summary(log, first_step_s).dump() << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, &o)) return usage();
  if (o.help) return usage(true);
  if (o.variant.empty()) o.variant = o.mode;
  if (!proto::is_valid_node(static_cast<uint8_t>(o.node)) || o.node > 255) {
    std::fprintf(stderr, "softjoint_plant_node: node id must be 1..55\n");
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const uint8_t node = static_cast<uint8_t>(o.node);

  closed_loop::Scenario sc;
  if (o.scenario == "idle") {
    sc.name = "idle";
    sc.duration_s = o.duration_s > 0 ? o.duration_s : 10.0;
  } else if (!closed_loop::builtin_scenario(o.scenario, mode_number(o.mode), &sc)) {
    std::fprintf(stderr, "softjoint_plant_node: unknown scenario '%s'\n", o.scenario.c_str());
    return 2;
  }
  if (o.duration_s > 0) sc.duration_s = o.duration_s;
  if (!o.operator_events) {  // the operator is someone else (cansend, ./softjoint ctl)
    sc.operator_events.clear();
    sc.heartbeat_period_ticks = 0;
  }
  sc.seed = o.seed;
  for (const std::string& s : o.plant_sets) sc.plant_overrides.push_back(s);
  std::string error;
  for (const std::string& spec : o.faults) {
    sim::FaultEvent fe;
    if (!sim::parse_fault(spec, &fe, &error)) {
      std::fprintf(stderr, "softjoint_plant_node: --fault '%s': %s\n", spec.c_str(), error.c_str());
      return 2;
    }
    closed_loop::add_plant_event(&sc, closed_loop::fault_at(0.0, fe));
  }
  // Events beyond a shortened duration are dropped (validate_scenario refuses them).
  auto cut = [&](auto* events) {
    const uint64_t end_us = closed_loop::to_us(sc.duration_s);
    while (!events->empty() && events->back().at_us > end_us) events->pop_back();
  };
  cut(&sc.operator_events);
  cut(&sc.plant_events);

  const std::string plant_file = o.plant_file.empty() ? sim::nominal_plant_params_path() : o.plant_file;
  sim::PlantParams params;
  if (!closed_loop::make_plant_params(sc, plant_file, &params, &error)) {
    std::fprintf(stderr, "softjoint_plant_node: %s\n", error.c_str());
    return 1;
  }

  hal::SocketCanBus system, plant_bus;
  hal::SocketCanOptions sys_opts;
  sys_opts.receive_own_frames = true;  // see bus_endpoint.hpp: the ordering guarantee
  hal::CanStatus s = o.slcan.empty() ? system.open(o.system_if.c_str(), sys_opts) : hal::CanStatus::kOk;
  if (s == hal::CanStatus::kOk && o.slcan.empty()) s = plant_bus.open(o.plant_if.c_str());
  if (s != hal::CanStatus::kOk) {
    std::fprintf(stderr, "softjoint_plant_node: cannot open %s/%s: %s\n", o.system_if.c_str(), o.plant_if.c_str(),
                 hal::to_string(s));
    return 1;
  }
  nodes::SlcanLink slcan;  // --slcan: both buses over one SLCAN stream (slcan_link.hpp); closed at exit
  if (!o.slcan.empty() && (o.realtime || !slcan.connect(o.slcan, o.timeout_s, &error))) {
    std::fprintf(stderr, "softjoint_plant_node: --slcan: %s\n", o.realtime ? "lockstep only" : error.c_str());
    return 1;
  }

  closed_loop::RunLog log;
  hal::MonotonicClock clock;
  const int64_t t0 = clock.now_ns();
  if (o.realtime) {
    if (!run_realtime(o, sc, params, &system, &plant_bus, &log, &error)) {
      std::fprintf(stderr, "softjoint_plant_node: %s\n", error.c_str());
      return 1;
    }
  } else {
    hal::CanBus* system_bus = o.slcan.empty() ? static_cast<hal::CanBus*>(&system) : slcan.system_bus();
    hal::CanBus* plant_io_bus = o.slcan.empty() ? static_cast<hal::CanBus*>(&plant_bus) : slcan.plant_bus();
    nodes::BusControllerEndpoint bus(system_bus, plant_io_bus, node, static_cast<int64_t>(o.timeout_s * 1e9));
    bus.set_spin(o.spin);
    ProgressEndpoint progress(&bus, o.progress_s, sc.duration_s, o.variant, o.pace, [&](uint64_t) {
      const int rc = write_outputs(o, sc, &log, true);
      std::fprintf(stderr, "[plant %s] %zu ticks logged before the signal\n", o.variant.c_str(), log.rows.size());
      std::exit(rc);
    });
    if (!closed_loop::run_lockstep(sc, params, &progress, &log, &error)) {
      std::fprintf(stderr, "softjoint_plant_node: %s\n", error.c_str());
      return 1;
    }
    if (bus.failed()) {
      std::fprintf(stderr, "softjoint_plant_node: the bus run failed: %s\n", bus.error().c_str());
      return 1;
    }
    std::fprintf(stderr, "[plant %s] %zu ticks, %llu frames sent, %.2f s wall\n", o.variant.c_str(), log.rows.size(),
                 static_cast<unsigned long long>(bus.frames_sent()),
                 static_cast<double>(clock.now_ns() - t0) * 1e-9);
  }
  return write_outputs(o, sc, &log, false);
}
