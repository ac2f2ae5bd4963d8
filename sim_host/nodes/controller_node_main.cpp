// softjoint_controller_node: the joint's controller as a Linux process -- the boards' application (firmware/app's
// JointApp: core's JointNode + JointController, parameter storage, overrun accounting) on a Linux BoardPort
// (linux_port.hpp: hal/linux's SocketCanBus, system bus vcan0 and plant I/O bus vcan1, CLOCK_MONOTONIC, a
// parameter file with the flash record's format).
//
//   MPC schedule (--mpc): inline (default) solves a due step inside the tick and applies it at once, the
//     in-process closed loop's schedule, so a lockstep run is bit-identical to it (the demo); split is the
//     boards' (the result applies at the next tick), with the MPC context run after each inner tick.
//   --params FILE: the stored parameters (a parameter set over the bus is stored there, restored at the next
//     start; a record with a bad CRC or another schema version is refused on stderr and the defaults run, which
//     every heartbeat's stored_params reports).
//   lockstep (default): one controller tick per lockstep_tick frame, at the tick's time. System-bus frames are
//     applied when the tick arrives, with the tick's time (as the in-process loop applies operator events).
//     With --trace FILE every tick's controller status goes to FILE (controller_trace.hpp). With --tick-timeout S
//     it falls back to the real-time loop (its own clock, from the last tick's time) once S s of wall time pass
//     without a tick: a killed plant node then ends in the supervisor's safe state, as on a board.
//     SIGUSR1 prints the counters line (the integration tests compare it with a candump log).
//   --realtime: its own 1 kHz loop on absolute CLOCK_MONOTONIC deadlines (sleep_until_ns), optionally
//     SCHED_FIFO (--fifo PRIO) and mlockall (--mlockall); at exit it prints a cyclictest-like wake-up latency
//     histogram, min / avg / max and the missed deadlines.

#include <poll.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/stat.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "controller_config_file.hpp"
#include "controller_trace.hpp"
#include "latency_histogram.hpp"
#include "operator_frames.hpp"
#include "linux_port.hpp"
#include "softjoint/hal/linux/monotonic_clock.hpp"
#include "softjoint/hal/linux/socketcan_bus.hpp"
#include "softjoint_fw/app/joint_app.hpp"

namespace {

using namespace softjoint;
namespace proto = protocol;

volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_report = 0;  // SIGUSR1: print the counters now (the integration tests read them)
void on_signal(int) { g_stop = 1; }
void on_report_signal(int) { g_report = 1; }

struct Options {
  bool realtime = false;
  std::string system_if = "vcan0";
  std::string plant_if = "vcan1";
  int node = 1;
  std::string controller_file;
  std::vector<std::string> sets;
  int telemetry_hz = 100;
  double duration_s = 0.0;  // realtime: 0 = until SIGINT/SIGTERM
  int fifo_priority = 0;
  bool mlock = false;
  std::string trace;
  std::string params;
  std::string mpc = "inline";
  double idle_exit_s = 0.0;  // lockstep: exit after this long without a tick once ticks came (0 = never)
  // lockstep: after this long (wall time) without a tick once ticks came, go on on its own clock, as a board's
  // timer would: a dead plant node then shows as stale sensors and the supervisor's safe state instead of a
  // frozen joint (0 = never; the demo leaves it off, a stall would break the determinism).
  double tick_timeout_s = 0.0;
  bool quiet = false;
  bool spin = false;  // lockstep: busy-wait on the sockets instead of poll() (see bus_endpoint.hpp)
  bool help = false;
};

constexpr const char* kHelp =
    "usage: softjoint_controller_node [OPTION]...\n"
    "The joint's controller: the boards' application (JointApp: core's JointNode + JointController) on SocketCAN,\n"
    "system bus (operator) and plant I/O bus (the simulated board's wiring, softjoint_plant_node). Protocol:\n"
    "protocol/PROTOCOL.md.\n"
    "\n"
    "  --lockstep          one tick per lockstep_tick frame from the plant node, at its time (default)\n"
    "  --realtime          its own 1 kHz loop on absolute CLOCK_MONOTONIC deadlines\n"
    "  --system IF         system bus interface (default vcan0)\n"
    "  --plant IF          plant I/O bus interface (default vcan1)\n"
    "  --node N            node id 1..55 (default 1): system-bus ids are N << 5 | command\n"
    "  --controller FILE   controller parameter file (default sim_host/params/controller_tuned.ini)\n"
    "  --set KEY=VALUE     override one key of that file (repeatable; keys: controller_config_file.hpp)\n"
    "  --params FILE       parameter storage: restored at start, written after each accepted parameter set\n"
    "                      (default: none, sets last until exit)\n"
    "  --mpc inline|split  MPC schedule: inline (default) solves in the tick as the in-process loop does; split\n"
    "                      as the boards (the result applies at the next tick)\n"
    "  --telemetry-hz N    telemetry_state/control rate, 0..500 (default 100)\n"
    "  --duration S        realtime: stop after S s (default 0: until SIGINT/SIGTERM)\n"
    "  --fifo PRIO         realtime: SCHED_FIFO at PRIO (needs the privilege; continues without)\n"
    "  --mlockall          realtime: lock the memory (mlockall)\n"
    "  --trace FILE        lockstep: every tick's controller status to FILE (binary, for softjoint_bus_finish)\n"
    "  --idle-exit S       lockstep: exit once S s of wall time pass without a tick after ticks came\n"
    "  --tick-timeout S    lockstep: after S s without a tick go on on its own clock (a dead plant then shows as\n"
    "                      stale sensors and the safe state, as on a board)\n"
    "  --quiet             no start line and no counters line at exit\n"
    "  --spin              lockstep: busy-wait on the sockets instead of poll()\n"
    "  -h, --help          this text\n"
    "Signals: SIGINT/SIGTERM stop it (counters line on stderr); SIGUSR1 prints the counters line now.\n";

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
    else if (a == "--mlockall") o->mlock = true;
    else if (a == "--quiet") o->quiet = true;
    else if (a == "--spin") o->spin = true;
    else if (a == "--system" && next(&v)) o->system_if = v;
    else if (a == "--plant" && next(&v)) o->plant_if = v;
    else if (a == "--node" && next(&v)) o->node = std::atoi(v.c_str());
    else if (a == "--controller" && next(&v)) o->controller_file = v;
    else if (a == "--set" && next(&v)) o->sets.push_back(v);
    else if (a == "--telemetry-hz" && next(&v)) o->telemetry_hz = std::atoi(v.c_str());
    else if (a == "--duration" && next(&v)) o->duration_s = std::atof(v.c_str());
    else if (a == "--fifo" && next(&v)) o->fifo_priority = std::atoi(v.c_str());
    else if (a == "--trace" && next(&v)) o->trace = v;
    else if (a == "--params" && next(&v)) o->params = v;
    else if (a == "--mpc" && next(&v)) o->mpc = v;
    else if (a == "--idle-exit" && next(&v)) o->idle_exit_s = std::atof(v.c_str());
    else if (a == "--tick-timeout" && next(&v)) o->tick_timeout_s = std::atof(v.c_str());
    else return false;
  }
  return true;
}

const char* stored_params_name(proto::StoredParams s) {
  switch (s) {
    case proto::StoredParams::kNone: return "none";
    case proto::StoredParams::kApplied: return "applied";
    case proto::StoredParams::kRefused: return "refused";
    case proto::StoredParams::kPartlyApplied: return "partly_applied";
  }
  return "unknown";
}

bool file_exists(const std::string& path) {
  struct stat st{};
  return ::stat(path.c_str(), &st) == 0;
}

class ControllerNode {
 public:
  ControllerNode(const Options& o, fw::app::JointApp* app, nodes::LinuxPort* port, hal::SocketCanBus* system,
                 hal::SocketCanBus* plant)
      : o_(o), app_(app), port_(port), system_(system), plant_(plant) {
    port_->on_refused([this](const proto::CanFrame& f, uint64_t now_us) {
      closed_loop::OperatorAction action;
      if (trace_.is_open() && nodes::operator_action_of(f, &action)) {
        trace_.refusal(closed_loop::Refusal{now_us, action, app_->node().counters().last_command_status});
      }
    });
  }

  int run_lockstep();
  // start_us: the controller's time at the first deadline's start (the last lockstep tick's, after a fallback).
  int run_realtime(uint64_t start_us = 0);

 private:
  void report_if_asked() {
    if (!g_report) return;
    g_report = 0;
    print_counters();
  }
  // One inner tick of the board and its MPC context (synchronously: the next tick takes the result) and its
  // background (parameter storage).
  void tick() {
    app_->inner_tick();
    if (port_->take_mpc_request()) app_->mpc_work();
    app_->background();
  }
  void print_counters() const {
    const joint::JointNodeCounters& c = app_->node().counters();
    const joint::ControllerStatus& s = app_->node().controller().status();
    const nodes::LinuxPortCounters& p = port_->counters();
    const fw::app::AppStats& a = app_->stats();
    std::fprintf(stderr,
                 "[controller] ticks %u, frames %u, accepted %u, refused %u, malformed %u, unknown %u, ignored %u, "
                 "wrong bus %u, params %u (refused %u), acks %u, odd stops %u, tx overflow %u, tx failed %llu, "
                 "overruns %u; state %s, "
                 "faults 0x%03x; system rx %llu (socket dropped %u), plant rx %llu (socket dropped %u), "
                 "system tx %llu (heartbeat %llu, telemetry %llu); "
                 "app: stored params %s, restored %u, stores %u (store failures %u), param frames held %u, "
                 "mpc requests %u (mpc overruns %u), late ticks %u, clock steps back %llu, "
                 "work ns: tick max %u, mpc median %u max %u\n",
                 c.ticks, c.frames_received, c.commands_accepted, c.commands_refused, c.malformed_frames,
                 c.unknown_frames, c.ignored_frames, c.wrong_bus_frames, c.param_requests, c.param_refused,
                 c.acks_sent, c.odd_emergency_stops, c.tx_overflows, static_cast<unsigned long long>(p.send_failures),
                 c.overruns, joint::to_string(s.state), static_cast<unsigned>(s.latched_faults),
                 static_cast<unsigned long long>(p.system_received), system_->error_counters().rx_overflows,
                 static_cast<unsigned long long>(p.plant_received), plant_->error_counters().rx_overflows,
                 static_cast<unsigned long long>(p.system_sent), static_cast<unsigned long long>(p.heartbeats_sent),
                 static_cast<unsigned long long>(p.telemetry_sent), stored_params_name(app_->stored_params()),
                 a.params_restored, a.param_stores, a.param_store_failures, a.param_frames_deferred, a.mpc_requests,
                 a.mpc_overruns, a.tick_overruns, static_cast<unsigned long long>(p.clock_steps_back),
                 a.tick_work_max, a.mpc_work.median(), a.mpc_work.max());
  }

  const Options& o_;
  fw::app::JointApp* app_;
  nodes::LinuxPort* port_;
  hal::SocketCanBus* system_;
  hal::SocketCanBus* plant_;
  nodes::TraceWriter trace_;
};

int ControllerNode::run_lockstep() {
  std::string error;
  if (!o_.trace.empty() && !trace_.open(o_.trace, &error)) {
    std::fprintf(stderr, "softjoint_controller_node: %s\n", error.c_str());
    return 1;
  }
  bool ticked = false;
  pollfd fds[2] = {{system_->native_handle(), POLLIN, 0}, {plant_->native_handle(), POLLIN, 0}};
  hal::MonotonicClock clock;
  int64_t last_tick_ns = clock.now_ns();
  bool flushed = false;
  while (!g_stop) {
    if (o_.spin) {
      // Busy-wait, but still flush the trace once the bus has been quiet for a while.
      if (clock.now_ns() - last_tick_ns > 200000000 && !flushed) {
        trace_.flush();
        flushed = true;
      }
    } else {
      const int r = ::poll(fds, 2, 200);
      if (r < 0 && errno != EINTR) break;
      if (r == 0) trace_.flush();  // idle: the plant node may be waiting to merge the trace
    }
    report_if_asked();
    port_->pump();
    // One inner tick per lockstep_tick, at its time; the system-bus frames pumped before it (everything the
    // operator sent before this tick, bus_endpoint.hpp) are applied in it.
    while (port_->lockstep_ticks_queued() > 0) {
      tick();
      trace_.row(nodes::trace_row(app_->last_tick_us(), app_->node().controller().status(), app_->last_outputs()));
      ticked = true;
      flushed = false;
      last_tick_ns = clock.now_ns();
    }
    if (ticked && o_.tick_timeout_s > 0 &&
        static_cast<double>(clock.now_ns() - last_tick_ns) * 1e-9 > o_.tick_timeout_s) {
      trace_.close();
      std::fprintf(stderr, "[controller] no lockstep tick for %.2f s: on its own clock from t = %.3f s\n",
                   o_.tick_timeout_s, static_cast<double>(app_->last_tick_us()) * 1e-6);
      return run_realtime(app_->last_tick_us());
    }
    if (ticked && o_.idle_exit_s > 0 &&
        static_cast<double>(clock.now_ns() - last_tick_ns) * 1e-9 > o_.idle_exit_s) {
      break;
    }
  }
  trace_.close();
  if (!o_.quiet) print_counters();
  return 0;
}

int ControllerNode::run_realtime(uint64_t start_us) {
  if (o_.mlock && ::mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    std::fprintf(stderr, "softjoint_controller_node: mlockall: %s (continuing)\n", std::strerror(errno));
  }
  if (o_.fifo_priority > 0) {
    sched_param sp{};
    sp.sched_priority = o_.fifo_priority;
    if (::sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
      std::fprintf(stderr, "softjoint_controller_node: SCHED_FIFO %d: %s (continuing)\n", o_.fifo_priority,
                   std::strerror(errno));
    }
  }
  constexpr int64_t kPeriod_ns = 1000000;
  nodes::LatencyHistogram hist;
  hal::MonotonicClock clock;
  const int64_t start_ns = clock.now_ns();
  const int64_t end_ns = o_.duration_s > 0 ? start_ns + static_cast<int64_t>(o_.duration_s * 1e9) : INT64_MAX;
  int64_t deadline = start_ns;
  port_->start_clock_at(start_us);  // the board's time goes on from here
  while (!g_stop) {
    deadline += kPeriod_ns;
    if (deadline > end_ns) break;
    hal::sleep_until_ns(deadline);
    hist.add(clock.now_ns() - deadline);
    report_if_asked();
    tick();  // JointApp counts a tick that came more than 1.5 periods late as an overrun (heartbeat)
    const int64_t done = clock.now_ns();
    if (done > deadline + kPeriod_ns) {
      hist.add_missed();
      // Skip the cycles already lost instead of running them back to back.
      while (deadline + kPeriod_ns < done) deadline += kPeriod_ns;
    }
  }
  hist.print(stdout);
  std::fflush(stdout);
  if (!o_.quiet) print_counters();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, &o)) return usage();
  if (o.help) return usage(true);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGUSR1, on_report_signal);
  if (o.controller_file.empty()) {
    o.controller_file = closed_loop::controller_params_path("controller_tuned.ini");
    if (!file_exists(o.controller_file)) o.controller_file = closed_loop::controller_params_path("controller_identified.ini");
  }
  joint::ControllerConfig config;
  std::string error;
  if (!closed_loop::load_controller_config(o.controller_file, o.sets, &config, &error)) {
    std::fprintf(stderr, "softjoint_controller_node: %s\n", error.c_str());
    return 2;
  }
  joint::JointNodeSettings settings;
  settings.node_id = static_cast<uint8_t>(o.node);
  settings.telemetry_rate_hz = static_cast<uint32_t>(o.telemetry_hz < 0 ? 0 : o.telemetry_hz);
  if (joint::validate(settings) != joint::JointNodeSettingsStatus::kOk) {
    std::fprintf(stderr, "softjoint_controller_node: %s\n", joint::to_string(joint::validate(settings)));
    return 2;
  }
  if (o.mpc != "inline" && o.mpc != "split") return usage();
  hal::SocketCanBus system, plant;
  hal::CanStatus s = system.open(o.system_if.c_str());
  if (s == hal::CanStatus::kOk) s = plant.open(o.plant_if.c_str());
  if (s != hal::CanStatus::kOk) {
    std::fprintf(stderr, "softjoint_controller_node: cannot open %s/%s: %s\n", o.system_if.c_str(),
                 o.plant_if.c_str(), hal::to_string(s));
    return 1;
  }
  nodes::LinuxPortSettings port_settings;
  port_settings.param_file = o.params;
  port_settings.plant_node = settings.node_id;
  // Lockstep waits for room in a flooded transmit queue (the plant waits for the valve command); real time gives
  // up at once (a late valve command is worse than the next tick's).
  port_settings.plant_send_timeout_ns = o.realtime ? 0 : 2000000000;
  hal::MonotonicClock clock;
  // The port (its frame rings), the controller (the MPC's fixed-size matrices) and the app: off the stack.
  auto port = std::make_unique<nodes::LinuxPort>(&system, &plant, &clock, port_settings);
  auto controller = std::make_unique<joint::JointController>();
  auto app = std::make_unique<fw::app::JointApp>(
      port.get(), controller.get(), o.mpc == "split" ? fw::app::MpcSchedule::kSplit : fw::app::MpcSchedule::kInline);
  const joint::ConfigError ce = app->boot(config, settings);
  if (ce != joint::ConfigError::kOk) {
    // The joint still comes up (in fault, kFaultInvalidParameters), as a board would.
    std::fprintf(stderr, "softjoint_controller_node: configuration refused (%s): %s\n", o.controller_file.c_str(),
                 closed_loop::describe_config_error(config, ce).c_str());
  }
  if (!o.quiet) {
    std::fprintf(stderr, "[controller] node %d on %s/%s, %s, config %s, mpc %s, params %s (stored %s)\n", o.node,
                 o.system_if.c_str(), o.plant_if.c_str(), o.realtime ? "real time" : "lockstep",
                 o.controller_file.c_str(), o.mpc.c_str(), o.params.empty() ? "none" : o.params.c_str(),
                 stored_params_name(app->stored_params()));
  }
  ControllerNode runner(o, app.get(), port.get(), &system, &plant);
  return o.realtime ? runner.run_realtime() : runner.run_lockstep();
}
