#include "bxcan.hpp"

#include "board.hpp"
#include "gpio.hpp"
#include "nvic.hpp"
#include "pins.hpp"
#include "rcc.hpp"
#include "softjoint/protocol/can_id.hpp"

namespace softjoint::board {
namespace {

constexpr uint32_t kCan1 = 0x40006400U;
volatile uint32_t& can(uint32_t offset) { return reg(kCan1 + offset); }

// Control and status (RM0090 32.9.2).
constexpr uint32_t kMcr = 0x000U;
constexpr uint32_t kMsr = 0x004U;
constexpr uint32_t kTsr = 0x008U;
constexpr uint32_t kRf0r = 0x00CU;
constexpr uint32_t kIer = 0x014U;
constexpr uint32_t kEsr = 0x018U;
constexpr uint32_t kBtr = 0x01CU;
// Mailboxes (32.9.3): TX n at 0x180 + 0x10 n, RX FIFO 0 at 0x1B0.
constexpr uint32_t kTxMailbox = 0x180U;
constexpr uint32_t kRxFifo0 = 0x1B0U;
constexpr uint32_t kIr = 0x0U;   // TIxR / RIxR
constexpr uint32_t kDtr = 0x4U;  // TDTxR / RDTxR
constexpr uint32_t kDlr = 0x8U;
constexpr uint32_t kDhr = 0xCU;
// Filters (32.9.4).
constexpr uint32_t kFmr = 0x200U;
constexpr uint32_t kFm1r = 0x204U;
constexpr uint32_t kFs1r = 0x20CU;
constexpr uint32_t kFfa1r = 0x214U;
constexpr uint32_t kFa1r = 0x21CU;
constexpr uint32_t kFilterBank = 0x240U;  // FiR1 at + 8 i, FiR2 at + 8 i + 4

constexpr uint32_t kMcrInrq = 1U << 0;
constexpr uint32_t kMcrSleep = 1U << 1;
constexpr uint32_t kMcrTxfp = 1U << 2;
constexpr uint32_t kMcrAbom = 1U << 6;
constexpr uint32_t kMsrInak = 1U << 0;
constexpr uint32_t kMsrErri = 1U << 2;
constexpr uint32_t kTsrTmeAll = 7U << 26;
constexpr uint32_t kTsrCodeShift = 24;
constexpr uint32_t kRf0rFmp = 3U << 0;
constexpr uint32_t kRf0rFull = 1U << 3;
constexpr uint32_t kRf0rFovr = 1U << 4;
constexpr uint32_t kRf0rRfom = 1U << 5;
constexpr uint32_t kTsrRqcpAll = (1U << 0) | (1U << 8) | (1U << 16);
constexpr uint32_t kIerTmeie = 1U << 0;
constexpr uint32_t kIerFmpie0 = 1U << 1;
constexpr uint32_t kIerFovie0 = 1U << 3;
constexpr uint32_t kIerEwgie = 1U << 8;
constexpr uint32_t kIerEpvie = 1U << 9;
constexpr uint32_t kIerBofie = 1U << 10;
constexpr uint32_t kIerLecie = 1U << 11;
constexpr uint32_t kIerErrie = 1U << 15;
constexpr uint32_t kEsrEwgf = 1U << 0;
constexpr uint32_t kEsrEpvf = 1U << 1;
constexpr uint32_t kEsrBoff = 1U << 2;
constexpr uint32_t kEsrLecMask = 7U << 4;
constexpr uint32_t kBtrLoopbackSilent = (1U << 30) | (1U << 31);
constexpr uint32_t kFmrFinit = 1U << 0;
constexpr uint32_t kIrTxrq = 1U << 0;
constexpr uint32_t kStidShift = 21;

constexpr int64_t kInitTimeout_ns = 10'000'000;

Bxcan1* g_open_bus = nullptr;

bool in_init() { return (can(kMsr) & kMsrInak) != 0U; }
bool not_in_init() { return !in_init(); }

void write_mailbox(const protocol::CanFrame& frame) {
  // CODE is the number of an empty mailbox when any is empty.
  const uint32_t box = (can(kTsr) >> kTsrCodeShift) & 3U;
  const uint32_t base = kTxMailbox + 0x10U * box;
  uint32_t low = 0;
  uint32_t high = 0;
  for (uint32_t i = 0; i < 4; ++i) {
    low |= static_cast<uint32_t>(frame.data[i]) << (8U * i);
    high |= static_cast<uint32_t>(frame.data[i + 4]) << (8U * i);
  }
  can(base + kIr) = frame.id << kStidShift;  // standard id, data frame, TXRQ clear
  can(base + kDtr) = frame.dlc;
  can(base + kDlr) = low;
  can(base + kDhr) = high;
  can(base + kIr) = (frame.id << kStidShift) | kIrTxrq;
}

}  // namespace

bool Bxcan1::wait_until(bool (*done)(), int64_t timeout_ns) const {
  if (done()) return true;
  if (timeout_ns == 0 || clock_ == nullptr) return false;
  const int64_t start = clock_->now_ns();
  while (!done()) {
    if (timeout_ns > 0 && clock_->now_ns() - start >= timeout_ns) return done();
  }
  return true;
}

hal::CanStatus Bxcan1::open(const BxcanSettings& settings) {
  if (!protocol::is_valid_node(settings.node_id)) return hal::CanStatus::kInvalidArgument;
  if (compute_can_bit_timing(kApb1ClockHz, settings.bitrate_bps, settings.sample_point_permille, &timing_) !=
      CanBitTimingStatus::kOk)
    return hal::CanStatus::kInvalidArgument;
  gpio::write(pins::kCanStandby, false);  // transceiver in normal mode
  gpio::configure(pins::kCanStandby, gpio::Mode::kOutput);
  gpio::configure(pins::kCanRx, gpio::Mode::kAlternate, gpio::Pull::kUp);
  gpio::configure(pins::kCanTx, gpio::Mode::kAlternate);
  rcc::enable(rcc::apb1enr(), rcc::kCan1En);

  // Out of sleep (the reset state) into initialisation: BTR is writable only there.
  can(kMcr) = (can(kMcr) & ~kMcrSleep) | kMcrInrq;
  if (!wait_until(in_init, kInitTimeout_ns)) return hal::CanStatus::kNoDevice;
  can(kMcr) = kMcrInrq | kMcrTxfp | kMcrAbom;  // NART = 0 (retransmit), RFLM = 0, no time-triggered mode
  can(kBtr) = can_btr_value(timing_) | (settings.loopback ? kBtrLoopbackSilent : 0U);

  const hal::CanFilter node = node_filter(settings.node_id);
  set_filters(&node, 1);

  can(kIer) = kIerTmeie | kIerFmpie0 | kIerFovie0 | kIerEwgie | kIerEpvie | kIerBofie | kIerLecie | kIerErrie;
  g_open_bus = this;
  nvic::set_priority(nvic::kCan1TxIrq, settings.rx_priority);
  nvic::set_priority(nvic::kCan1Rx0Irq, settings.rx_priority);
  nvic::set_priority(nvic::kCan1SceIrq, settings.rx_priority);
  nvic::enable(nvic::kCan1TxIrq);
  nvic::enable(nvic::kCan1Rx0Irq);
  nvic::enable(nvic::kCan1SceIrq);

  // Leaving initialisation takes 11 recessive bits on RX: a missing transceiver shows up here.
  can(kMcr) = can(kMcr) & ~kMcrInrq;
  if (!wait_until(not_in_init, kInitTimeout_ns)) return hal::CanStatus::kNoDevice;
  open_ = true;
  return hal::CanStatus::kOk;
}

void Bxcan1::fill_mailboxes() {
  while (tx_count_ > 0 && (can(kTsr) & kTsrTmeAll) != 0U) {
    write_mailbox(tx_queue_[tx_head_]);
    tx_head_ = (tx_head_ + 1) % kTxQueueCapacity;
    tx_count_ = tx_count_ - 1;
  }
}

hal::CanStatus Bxcan1::send(const protocol::CanFrame& frame, int64_t timeout_ns) {
  if (!open_) return hal::CanStatus::kNotOpen;
  if (hal::validate_can_frame(frame) != hal::CanStatus::kOk) return hal::CanStatus::kInvalidArgument;
  if ((can(kEsr) & kEsrBoff) != 0U) return hal::CanStatus::kBusOff;
  const int64_t start = (timeout_ns != 0 && clock_ != nullptr) ? clock_->now_ns() : 0;
  for (;;) {
    // The queue is shared with the TX interrupt: a short critical section instead of a lock-free ring, because
    // the mailboxes themselves must be filled by one side at a time too.
    const uint32_t primask = nvic::save_and_disable_interrupts();
    bool queued = false;
    if (tx_count_ < kTxQueueCapacity) {
      tx_queue_[(tx_head_ + tx_count_) % kTxQueueCapacity] = frame;
      tx_count_ = tx_count_ + 1;
      queued = true;
    }
    fill_mailboxes();
    nvic::restore_interrupts(primask);
    if (queued) return hal::CanStatus::kOk;
    const bool expired =
        timeout_ns == 0 || clock_ == nullptr || (timeout_ns > 0 && clock_->now_ns() - start >= timeout_ns);
    if (expired) {
      ++tx_timeouts_;
      return (can(kEsr) & kEsrBoff) != 0U ? hal::CanStatus::kBusOff : hal::CanStatus::kNoBuffer;
    }
  }
}

void Bxcan1::on_tx_interrupt() {
  can(kTsr) = kTsrRqcpAll;  // rc_w1: acknowledges the finished requests (and their TXOK/ALST/TERR)
  fill_mailboxes();
}

void Bxcan1::on_rx0_interrupt() {
  uint32_t rf0r = can(kRf0r);
  if ((rf0r & kRf0rFovr) != 0U) {
    rx_overflows_.fetch_add(1, std::memory_order_relaxed);
    can(kRf0r) = kRf0rFovr | kRf0rFull;  // rc_w1
  }
  while ((can(kRf0r) & kRf0rFmp) != 0U) {
    const uint32_t rir = can(kRxFifo0 + kIr);
    const uint32_t rdtr = can(kRxFifo0 + kDtr);
    const uint32_t low = can(kRxFifo0 + kDlr);
    const uint32_t high = can(kRxFifo0 + kDhr);
    can(kRf0r) = kRf0rRfom;  // release the FIFO output mailbox
    const uint32_t head = rx_head_.load(std::memory_order_relaxed);
    if (head - rx_tail_.load(std::memory_order_acquire) >= kRxRingCapacity) {
      rx_overflows_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    Slot& slot = rx_[head & (kRxRingCapacity - 1U)];
    slot.frame.id = rir >> kStidShift;
    slot.frame.dlc = static_cast<uint8_t>(rdtr & 0xFU);
    for (uint32_t i = 0; i < 4; ++i) {
      slot.frame.data[i] = static_cast<uint8_t>(low >> (8U * i));
      slot.frame.data[i + 4] = static_cast<uint8_t>(high >> (8U * i));
    }
    slot.timestamp_ns = clock_ != nullptr ? clock_->now_ns() : 0;
    rx_head_.store(head + 1, std::memory_order_release);
  }
  (void)rf0r;
}

void Bxcan1::on_sce_interrupt() {
  const uint32_t esr = can(kEsr);
  if ((esr & kEsrLecMask) != 0U) {
    error_frames_.fetch_add(1, std::memory_order_relaxed);
    can(kEsr) = esr & ~kEsrLecMask;  // LEC is software-clearable; the other fields are read-only
  }
  const bool bus_off = (esr & kEsrBoff) != 0U;
  if (bus_off && !was_bus_off_) bus_off_events_.fetch_add(1, std::memory_order_relaxed);
  was_bus_off_ = bus_off;
  can(kMsr) = kMsrErri;  // rc_w1: ends the interrupt
}

hal::CanStatus Bxcan1::receive(protocol::CanFrame* frame, int64_t* timestamp_ns, int64_t timeout_ns) {
  if (frame == nullptr) return hal::CanStatus::kInvalidArgument;
  if (!open_) return hal::CanStatus::kNotOpen;
  const int64_t start = (timeout_ns != 0 && clock_ != nullptr) ? clock_->now_ns() : 0;
  for (;;) {
    const uint32_t tail = rx_tail_.load(std::memory_order_relaxed);
    if (rx_head_.load(std::memory_order_acquire) != tail) {
      const Slot& slot = rx_[tail & (kRxRingCapacity - 1U)];
      *frame = slot.frame;
      if (timestamp_ns != nullptr) *timestamp_ns = slot.timestamp_ns;
      rx_tail_.store(tail + 1, std::memory_order_release);
      return hal::CanStatus::kOk;
    }
    if (timeout_ns == 0 || clock_ == nullptr) return hal::CanStatus::kTimeout;
    if (timeout_ns > 0 && clock_->now_ns() - start >= timeout_ns) return hal::CanStatus::kTimeout;
  }
}

hal::CanStatus Bxcan1::set_filters(const hal::CanFilter* filters, size_t count) {
  CanFilterBank banks[kCan1FilterBanks];
  if (count > hal::kMaxCanFilters) return hal::CanStatus::kInvalidArgument;
  const size_t used = can_filter_banks(filters, count, banks, kCan1FilterBanks);
  if (used == SIZE_MAX) return hal::CanStatus::kInvalidArgument;
  rcc::enable(rcc::apb1enr(), rcc::kCan1En);
  // Filter initialisation mode: reception pauses for the few bus cycles this takes.
  can(kFmr) = can(kFmr) | kFmrFinit;
  can(kFa1r) = 0;
  constexpr uint32_t kCan1Banks = (1U << kCan1FilterBanks) - 1U;
  can(kFm1r) = can(kFm1r) & ~kCan1Banks;    // mask mode
  can(kFs1r) = can(kFs1r) & ~kCan1Banks;    // 16-bit scale
  can(kFfa1r) = can(kFfa1r) & ~kCan1Banks;  // FIFO 0
  uint32_t active = 0;
  for (size_t i = 0; i < used; ++i) {
    can(kFilterBank + 8U * i) = banks[i].fr1;
    can(kFilterBank + 8U * i + 4U) = banks[i].fr2;
    active |= 1U << i;
  }
  can(kFa1r) = active;
  can(kFmr) = can(kFmr) & ~kFmrFinit;
  return hal::CanStatus::kOk;
}

hal::CanBusState Bxcan1::state() const {
  const uint32_t esr = can(kEsr);
  if ((esr & kEsrBoff) != 0U) return hal::CanBusState::kBusOff;
  if ((esr & kEsrEpvf) != 0U) return hal::CanBusState::kErrorPassive;
  if ((esr & kEsrEwgf) != 0U) return hal::CanBusState::kErrorWarning;
  return hal::CanBusState::kErrorActive;
}

hal::CanErrorCounters Bxcan1::error_counters() const {
  const uint32_t esr = can(kEsr);
  hal::CanErrorCounters c;
  c.tx_error_count = static_cast<uint8_t>(esr >> 16);
  c.rx_error_count = static_cast<uint8_t>(esr >> 24);
  c.error_frames = error_frames_.load(std::memory_order_relaxed);
  c.bus_off_events = bus_off_events_.load(std::memory_order_relaxed);
  c.rx_overflows = rx_overflows_.load(std::memory_order_relaxed);
  c.tx_timeouts = tx_timeouts_;
  return c;
}

}  // namespace softjoint::board

extern "C" void CAN1_TX_IRQHandler() {
  if (softjoint::board::g_open_bus != nullptr) softjoint::board::g_open_bus->on_tx_interrupt();
}

extern "C" void CAN1_RX0_IRQHandler() {
  if (softjoint::board::g_open_bus != nullptr) softjoint::board::g_open_bus->on_rx0_interrupt();
}

extern "C" void CAN1_SCE_IRQHandler() {
  if (softjoint::board::g_open_bus != nullptr) softjoint::board::g_open_bus->on_sce_interrupt();
}
