#pragma once
// What a board gives the application (JointApp): sensors, valves, the system bus, a time base, the two execution
// contexts, the watchdog and parameter storage. One implementation per board (firmware/boards/<board>/, and the
// Linux controller node's, sim_host/nodes/linux_port.hpp); the application itself is board-independent and also
// runs on the host in tests with a fake port.
//
// Contexts (who calls what):
//   - inner tick (the 1 kHz timer interrupt, high priority): JointApp::inner_tick() calls now_us(),
//     read_sensors(), write_valves(), receive_*_frame(), send_*_frame(), request_mpc(), kick_watchdog(),
//     work_counter(). These must be callable from that interrupt and must not block.
//   - MPC (a lower-priority interrupt, e.g. PendSV): the board runs JointApp::mpc_work() there when request_mpc()
//     asked for it. mpc_work() calls work_counter() only.
//   - background (thread mode, main loop): JointApp::background() calls store_parameters() (may block: it is only
//     asked for while the joint is disarmed).
// Frames the board receives in its own interrupts must be queued by the board until the inner tick takes them.
//
// No virtual destructor on purpose: ports are static objects, never deleted through this interface (a virtual
// destructor would pull operator delete into a heap-free image).

#include <cstdint>

#include "softjoint/estimation/imu_sample.hpp"
#include "softjoint/joint/joint_node.hpp"
#include "softjoint/protocol/can_frame.hpp"
#include "softjoint_fw/app/param_record.hpp"

namespace softjoint::fw::app {

// At most this many system-bus frames are handled per inner tick (a held parameter frame counts as one); the rest
// wait in the port's receive ring, in order, for the next ticks (a full ring counts what it drops). This bounds the
// tick by design: an operator frame costs 300 (heartbeat) to 640 (setpoint and its ack) M4F instructions, and the
// bus can carry 8 a tick, which on the heaviest tick (heartbeat + telemetry + MPC request, every 300 ms) would
// overrun it. 2, so that an operator's heartbeat and a command sent together take effect together (every
// built-in scenario puts at most 2 frames on one tick, so a lockstep bus run stays bit-identical to the
// in-process run); with 2 on the heaviest tick it stays within 10 k instructions (tests/firmware/images/
// tick_bound.cpp, firmware_tick_bound).
inline constexpr uint32_t kMaxSystemFramesPerTick = 2;

// The samples a board took since the last inner tick; a field counts only when its fresh flag is set.
struct SensorReadings {
  bool pressure_fresh = false;
  float pressure_kPa[2] = {0.0f, 0.0f};  // gauge, bladder 0 and 1
  bool imu_fresh = false;
  estimation::ImuSample imu;
};

// What load_parameters() found.
enum class StoredRecord : uint8_t {
  kNone = 0,  // nothing stored (first boot, an erased sector, no file): the defaults
  kLoaded,    // a valid record, in *record
  kRefused,   // something stored but refused (bad CRC, another schema version, malformed): the defaults
};

class BoardPort {
 public:
  // Microseconds since boot, monotonic (the tick's time stamp; the controller reads no clock of its own).
  virtual uint64_t now_us() = 0;

  // Sensors sampled for this tick (ADC/DMA buffers, the IMU). A simulated board whose samples come as plant I/O
  // frames leaves both flags false.
  virtual void read_sensors(SensorReadings* readings) = 0;
  // Valve commands in [-1, 1] (positive fills, negative vents), one per bladder. A simulated board may ignore
  // this: its valves are the plant I/O bus's valve_command frame (send_plant_frame).
  virtual void write_valves(const float command[2]) = 0;

  // The system bus (operator <-> joint). receive: false when nothing is queued. send: false if it was dropped.
  virtual bool receive_system_frame(protocol::CanFrame* frame) = 0;
  // The most system frames one inner tick handles (JointApp reads it once a tick): kMaxSystemFramesPerTick on the
  // boards, whose tick has an instruction budget and whose receive ring holds the rest.
  virtual uint32_t system_frames_per_tick() { return kMaxSystemFramesPerTick; }
  virtual bool send_system_frame(const protocol::CanFrame& frame) = 0;
  // The plant I/O bus (simulated boards only; a real board returns false from both).
  virtual bool receive_plant_frame(protocol::CanFrame* frame) = 0;
  virtual bool send_plant_frame(const protocol::CanFrame& frame) = 0;

  // Make the low-priority context run JointApp::mpc_work() soon (pend PendSV or a software interrupt).
  virtual void request_mpc() = 0;

  // Called once per inner tick that ran to the end.
  virtual void kick_watchdog() = 0;

  // Parameter storage (the record of param_record.hpp on the board's medium). load: *record is filled only when
  // it returns kLoaded; a refusal is the board's to explain (its log, a status word). store: false on failure.
  virtual StoredRecord load_parameters(ParameterRecord* record) = 0;
  virtual bool store_parameters(const ParameterRecord& record) = 0;

  // A free-running counter to measure work with: differences of two reads (wrap-safe in uint32) times
  // work_per_count() are instructions on mps2 under `qemu -icount shift=0`, CPU cycles on silicon.
  virtual uint32_t work_counter() = 0;
  virtual uint32_t work_per_count() = 0;
  // Work units per second (for the telemetry's solve time): 1e9 on mps2 under -icount shift=0, the core clock.
  virtual uint32_t work_per_second() = 0;

  // Told after each system-bus frame the inner tick handed to the node, with the node's verdict (a host board's
  // trace records the refusals). Nothing to do on a board.
  virtual void system_frame_handled(const protocol::CanFrame& frame, joint::FrameOutcome outcome, uint64_t now_us) {
    (void)frame;
    (void)outcome;
    (void)now_us;
  }

 protected:
  BoardPort() = default;
  ~BoardPort() = default;
  BoardPort(const BoardPort&) = delete;
  BoardPort& operator=(const BoardPort&) = delete;
};

}  // namespace softjoint::fw::app
