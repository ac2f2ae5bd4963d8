#pragma once
// The joint's firmware application, the same on every board: core's JointNode and JointController (the code the
// host controller node runs) on a BoardPort, split into the board's execution contexts.
//
//   inner_tick()  -- the 1 kHz tick, high priority (board: SysTick or a timer interrupt). In order: the plant I/O
//                    frames (simulated boards), a finished MPC result from the mailbox, the system-bus frames
//                    (at most kMaxSystemFramesPerTick; commands take effect at this tick's time), the board's
//                    sensors, JointController::tick_inner()
//                    (Kalman filter, supervisor, state machine, PID loops; it applies the MPC result), the valves,
//                    the outgoing frames, the watchdog. A due MPC step is posted to the mailbox and the MPC context
//                    is requested.
//   mpc_work()    -- the MPC, lower priority (board: PendSV). Solves the posted request, if any.
//   background()  -- thread mode: stores parameters after a successful parameter set (disarmed only).
//
// Time: in lockstep (a simulated board whose plant sends lockstep_tick frames) the tick's time is the plant's
// tick time; otherwise port->now_us().
//
// Overruns, reported in the heartbeat's loop_overrun flag (JointNode::report_loop_timing):
//   - an MPC step fell due while the previous one was still being solved (the new one is skipped; the loops
//     keep tracking the last P_D),
//   - the inner tick started more than 1.5 inner periods after the previous one (a tick was lost).
// The MPC's own bound: every solve stops within its work budget (MpcSettings::work_budget, 280 k M4F
// instructions, half the MPC period at 168 MHz) and then hands over the best feasible plan; such solves are
// counted (mpc_budget_exhausted, also the heartbeat's mpc_budget_exhausted flag). Solves that took longer than
// the budget or than the MPC period at kTargetCoreHz (counting one instruction per cycle) are counted too: both
// must stay 0.
//
// MPC schedule: kSplit is the boards' (above). kInline solves a due step inside the inner tick and applies it at
// once (JointNode::tick, JointController::tick): the in-process closed loop's schedule, which a host board in
// lockstep runs to stay bit-identical to it; a solve's work then counts with its tick, the mailbox stays idle.
//
// Stored parameters: after an accepted set, background() stores every writable parameter that differs from the
// image's default. boot() applies the record the port loaded, entry by entry through JointNode::set_param (the
// bus's checks, so a value beyond a limit of this image is refused), and every heartbeat reports the outcome
// (stored_params: none, applied, refused, partly_applied).
//
// Parameter frames (param_request) are held back while an MPC solve is in flight, because a parameter set
// reconfigures the controller (JointController::configure must not run under a solve).

#include <cstdint>

#include "softjoint/joint/joint_node.hpp"
#include "softjoint_fw/app/board_port.hpp"
#include "softjoint_fw/app/mpc_mailbox.hpp"
#include "softjoint_fw/app/work_stats.hpp"

namespace softjoint::fw::app {

// The real board's core clock (stm32f405 at 168 MHz): the measure of an MPC overrun on silicon.
inline constexpr uint32_t kTargetCoreHz = 168000000u;

// Where one inner tick's work went and what it did (work in work_per_count units, like tick_work_max). The
// phases are consecutive, so they add up to the whole tick. AppStats keeps the kWorstTicks longest ticks of a run:
// the worst case explained, not only measured.
enum TickEvent : uint16_t {
  kTickMpcArrived = 1u << 0,    // a finished solve was taken from the mailbox
  kTickMpcApplied = 1u << 1,    // the controller applied an MPC result
  kTickMpcRequested = 1u << 2,  // an MPC step was posted
  kTickHeartbeat = 1u << 3,     // a heartbeat was queued
  kTickTelemetry = 1u << 4,     // a telemetry pair was queued
  kTickStateChange = 1u << 5,   // the joint's state or mode changed (a command or the supervisor)
  kTickLockstep = 1u << 6,      // timed by a lockstep_tick frame
};

struct TickProfile {
  uint32_t tick = 0;            // its index: 0 for the first tick of the run
  uint32_t work = 0;            // the whole tick
  uint32_t plant_rx_work = 0;   // plant I/O frames decoded (drain_plant_frames)
  uint32_t system_rx_work = 0;  // the mailbox taken, the system-bus frames handled and answered
  uint32_t control_work = 0;    // inputs, JointNode::tick_split (the controller's tick, heartbeat, telemetry)
  uint32_t tx_work = 0;         // the MPC request posted, the frames sent, the watchdog kicked
  uint8_t plant_frames = 0;
  uint8_t system_frames = 0;
  uint8_t frames_sent = 0;      // system-bus and plant frames handed to the port
  uint16_t events = 0;          // TickEvent bits
};

inline constexpr int kWorstTicks = 4;


struct AppStats {
  uint32_t ticks = 0;
  uint32_t lockstep_ticks = 0;       // ticks timed by a lockstep_tick frame
  uint32_t mpc_requests = 0;         // requests posted
  uint32_t mpc_applied = 0;          // results applied by the controller
  uint32_t mpc_overruns = 0;         // steps skipped because the previous solve was still running
  uint32_t tick_overruns = 0;        // inner ticks that came more than 1.5 periods late
  uint32_t mpc_budget_exhausted = 0;  // solves that ran out of their work budget (their plan: the best feasible)
  uint32_t mpc_over_budget = 0;      // solves whose measured work exceeded the configured work budget
  uint32_t mpc_overruns_target = 0;  // solves longer than the MPC period at kTargetCoreHz (1 instruction/cycle)
  uint32_t tx_dropped = 0;           // frames the port refused
  uint32_t param_frames_deferred = 0;
  uint32_t param_stores = 0;
  uint32_t param_store_failures = 0;
  uint32_t params_restored = 0;      // stored parameters applied at boot
  uint32_t tick_work_max = 0;        // work of the longest inner tick (work_per_count units)
  uint64_t tick_work_total = 0;
  TickProfile worst_ticks[kWorstTicks];  // the longest ticks, longest first (work 0: not yet filled)
  WorkStats mpc_work;                // work per MPC solve
};

enum class MpcSchedule : uint8_t { kSplit = 0, kInline };

class JointApp {
 public:
  // The port and the controller (static storage, it holds the MPC's matrices) must outlive the app.
  JointApp(BoardPort* port, joint::JointController* controller, MpcSchedule schedule = MpcSchedule::kSplit)
      : port_(port), controller_(controller), node_(controller), schedule_(schedule) {}

  // Configures the node and applies the stored parameters (those the controller accepts). Returns the boot
  // configuration's verdict (JointNode::boot).
  joint::ConfigError boot(const joint::ControllerConfig& config, const joint::JointNodeSettings& settings);

  void inner_tick();
  void mpc_work();
  void background();

  const AppStats& stats() const { return stats_; }
  const joint::JointNode& node() const { return node_; }
  const MpcMailbox& mailbox() const { return mailbox_; }
  // The last inner tick's time and outputs (a host board's trace).
  uint64_t last_tick_us() const { return last_tick_us_; }
  const joint::TickOutputs& last_outputs() const { return last_outputs_; }
  protocol::StoredParams stored_params() const { return stored_params_; }

 private:
  uint32_t work_since(uint32_t counter0);
  // Both return the frames taken from the port.
  uint32_t drain_plant_frames(bool* lockstep, uint32_t* lockstep_time_us);
  uint32_t drain_system_frames(uint64_t now_us, uint32_t* sent);
  // Returns the frames handed to the port.
  uint32_t send_frames(const joint::TickOutputs& out);
  uint32_t send_system_frames();
  void keep_if_worst(const TickProfile& profile);
  void note_param_set(const protocol::CanFrame& frame, uint32_t refused_before);

  BoardPort* port_;
  joint::JointController* controller_;
  joint::JointNode node_;
  MpcSchedule schedule_;
  joint::TickOutputs last_outputs_;
  protocol::StoredParams stored_params_ = protocol::StoredParams::kNone;
  MpcMailbox mailbox_;
  AppStats stats_;
  uint64_t inner_period_us_ = 1000;
  uint32_t mpc_period_work_ = 0;      // the MPC period at kTargetCoreHz, in work units (instructions)
  uint64_t last_tick_us_ = 0;
  bool has_ticked_ = false;
  joint::MpcRequest dropped_request_;  // where a request due while the mailbox is busy goes (an overrun)
  protocol::CanFrame held_param_frame_;  // a parameter frame waiting for the MPC to go idle
  bool param_frame_held_ = false;
  volatile bool store_pending_ = false;  // set by the inner tick, served by background()
  ParameterRecord record_;  // boot()'s and background()'s (a member: 900 B off the stack of either)
};

}  // namespace softjoint::fw::app
