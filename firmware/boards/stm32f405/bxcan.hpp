#pragma once
// bxCAN1 (RM0090 32): the system bus as a hal::CanBus, register level.
//
//   - bit timing from PCLK1 (42 MHz) for the configured bitrate, sample point ~87.5 % (portable/can_bit_timing);
//   - acceptance filters in 16-bit mask mode, all into FIFO 0 (set_filters; open() installs the node's range);
//   - transmit through the three mailboxes with TXFP = 1, so frames leave in the order they were requested; a
//     16-frame software queue in front of them, refilled by the mailbox-empty interrupt (CAN1_TX), takes the
//     bursts of a tick (heartbeat, the telemetry pair, parameter answers) without dropping the fourth frame;
//   - receive: the FIFO 0 interrupt (CAN1_RX0) moves frames with their time stamp into a software ring, so the
//     3-deep hardware FIFO never overruns while the inner tick runs; hardware overruns (FOVR0) and software ring
//     overflows are both counted as rx_overflows;
//   - errors: the status-change interrupt (CAN1_SCE) counts error frames (LEC) and bus-off transitions; ABOM = 1
//     makes the controller leave bus-off by itself after 128 x 11 recessive bits (ISO 11898-1), and the TEC/REC
//     and state come from CAN_ESR.
// Timeouts busy-wait on the microsecond clock (there is no scheduler to yield to).

#include <atomic>
#include <cstddef>
#include <cstdint>

#include "can_bit_timing.hpp"
#include "softjoint/hal/can_bus.hpp"
#include "softjoint/hal/clock.hpp"

namespace softjoint::board {

struct BxcanSettings {
  uint32_t bitrate_bps = 1'000'000;
  uint32_t sample_point_permille = 875;
  uint8_t node_id = 1;             // open() accepts node_id << 5 | any command
  uint32_t rx_priority = 1;        // NVIC priority of the receive and error interrupts (0 = most urgent)
  bool loopback = false;           // LBKM + SILM: self-test without a bus
};

class Bxcan1 final : public hal::CanBus {
 public:
  static constexpr size_t kRxRingCapacity = 32;  // power of two
  static constexpr size_t kTxQueueCapacity = 16;

  explicit Bxcan1(const hal::Clock* clock) : clock_(clock) {}
  // A static object, never deleted. hal's interfaces have virtual destructors, so the compiler emits a deleting
  // destructor; this class operator delete keeps it off the global one (and with it malloc/free).
  static void operator delete(void*) { __builtin_trap(); }

  // Pins, clock, bit timing, the node filter, interrupts; leaves initialisation mode. kInvalidArgument for a
  // bitrate that cannot be made exactly or a node outside 1..55, kNoDevice when the controller does not leave
  // initialisation (no transceiver, RX stuck dominant) within 10 ms.
  hal::CanStatus open(const BxcanSettings& settings);
  CanBitTiming timing() const { return timing_; }

  hal::CanStatus send(const protocol::CanFrame& frame, int64_t timeout_ns) override;
  hal::CanStatus receive(protocol::CanFrame* frame, int64_t* timestamp_ns, int64_t timeout_ns) override;
  hal::CanStatus set_filters(const hal::CanFilter* filters, size_t count) override;
  hal::CanBusState state() const override;
  hal::CanErrorCounters error_counters() const override;

  // Interrupt entry points (CAN1_TX/RX0/SCE_IRQHandler call these on the open instance).
  void on_tx_interrupt();
  void on_rx0_interrupt();
  void on_sce_interrupt();
  size_t tx_queued() const { return tx_count_; }

 private:
  bool wait_until(bool (*done)(), int64_t timeout_ns) const;
  // Moves queued frames into free mailboxes, oldest first. Interrupts masked or in the TX interrupt.
  void fill_mailboxes();

  const hal::Clock* clock_;
  bool open_ = false;
  CanBitTiming timing_;
  struct Slot {
    protocol::CanFrame frame;
    int64_t timestamp_ns;
  };
  Slot rx_[kRxRingCapacity];
  std::atomic<uint32_t> rx_head_{0};  // written by the RX interrupt
  std::atomic<uint32_t> rx_tail_{0};  // written by receive()
  std::atomic<uint32_t> rx_overflows_{0};
  std::atomic<uint32_t> error_frames_{0};
  std::atomic<uint32_t> bus_off_events_{0};
  protocol::CanFrame tx_queue_[kTxQueueCapacity];
  size_t tx_head_ = 0;  // oldest queued frame
  volatile size_t tx_count_ = 0;
  uint32_t tx_timeouts_ = 0;
  bool was_bus_off_ = false;
};

}  // namespace softjoint::board
