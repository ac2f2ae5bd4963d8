#include "pressure_adc.hpp"

#include "board.hpp"
#include "gpio.hpp"
#include "nvic.hpp"
#include "pins.hpp"
#include "rcc.hpp"
#include "timers.hpp"

namespace softjoint::board {
namespace {

// ADC1 (RM0090 13.13).
constexpr uint32_t kAdc1 = 0x40012000U;
constexpr uint32_t kAdcSr = 0x00U;
constexpr uint32_t kAdcCr1 = 0x04U;
constexpr uint32_t kAdcCr2 = 0x08U;
constexpr uint32_t kAdcSmpr1 = 0x0CU;
constexpr uint32_t kAdcSqr1 = 0x2CU;
constexpr uint32_t kAdcSqr3 = 0x34U;
constexpr uint32_t kAdcDr = 0x4CU;
constexpr uint32_t kAdcCcr = 0x40012304U;  // common control
constexpr uint32_t kSrOvr = 1U << 5;
constexpr uint32_t kCr1Scan = 1U << 8;
constexpr uint32_t kCr2Adon = 1U << 0;
constexpr uint32_t kCr2Dma = 1U << 8;
constexpr uint32_t kCr2Dds = 1U << 9;  // keep issuing DMA requests after the last transfer (circular mode)
constexpr uint32_t kCr2ExtselTim2Trgo = 6U << 24;
constexpr uint32_t kCr2ExtenRising = 1U << 28;
constexpr uint32_t kCcrAdcpreDiv4 = 1U << 16;  // PCLK2 84 MHz / 4 = 21 MHz (ADCCLK max 36 MHz)
constexpr uint32_t kSmp84Cycles = 4U;          // (84 + 12) / 21 MHz = 4.6 us per channel: a divider source is fine

// DMA2 stream 0 (RM0090 10.5).
constexpr uint32_t kDma2 = 0x40026400U;
constexpr uint32_t kDmaLisr = 0x00U;
constexpr uint32_t kDmaLifcr = 0x08U;
constexpr uint32_t kS0cr = 0x10U;
constexpr uint32_t kS0ndtr = 0x14U;
constexpr uint32_t kS0par = 0x18U;
constexpr uint32_t kS0m0ar = 0x1CU;
constexpr uint32_t kS0fcr = 0x24U;
constexpr uint32_t kStream0Flags = 0x3DU;  // FEIF0, DMEIF0, TEIF0, HTIF0, TCIF0
constexpr uint32_t kHtif0 = 1U << 4;
constexpr uint32_t kTcif0 = 1U << 5;
constexpr uint32_t kCrEn = 1U << 0;
constexpr uint32_t kCrHtie = 1U << 3;
constexpr uint32_t kCrTcie = 1U << 4;
constexpr uint32_t kCrCirc = 1U << 8;
constexpr uint32_t kCrMinc = 1U << 10;
constexpr uint32_t kCrPsize16 = 1U << 11;
constexpr uint32_t kCrMsize16 = 1U << 13;
constexpr uint32_t kCrPlHigh = 2U << 16;  // channel 0 (CHSEL = 0): ADC1

// TIM2 (RM0090 18.4).
constexpr uint32_t kTim2 = 0x40000000U;
constexpr uint32_t kTimCr1 = 0x00U;
constexpr uint32_t kTimCr2 = 0x04U;
constexpr uint32_t kTimEgr = 0x14U;
constexpr uint32_t kTimPsc = 0x28U;
constexpr uint32_t kTimArr = 0x2CU;
constexpr uint32_t kTimMmsUpdate = 2U << 4;  // TRGO on update

constexpr uint32_t kSramStart = 0x20000000U;
constexpr uint32_t kSramEnd = 0x20020000U;

// The DMA target: interleaved scans, [scan][channel]. .bss, i.e. SRAM (see the header).
volatile uint16_t g_samples[PressureAdc::kScans * PressureAdc::kChannels];
PressureAdc* g_adc = nullptr;

volatile uint32_t& adc(uint32_t offset) { return reg(kAdc1 + offset); }
volatile uint32_t& dma(uint32_t offset) { return reg(kDma2 + offset); }

void stream_off() {
  dma(kS0cr) = dma(kS0cr) & ~kCrEn;
  for (int i = 0; i < 1000 && (dma(kS0cr) & kCrEn) != 0U; ++i) {
  }
  dma(kDmaLifcr) = kStream0Flags;
}

void stream_on() {
  dma(kS0ndtr) = static_cast<uint32_t>(PressureAdc::kScans * PressureAdc::kChannels);
  dma(kS0par) = kAdc1 + kAdcDr;
  dma(kS0m0ar) = static_cast<uint32_t>(reinterpret_cast<uintptr_t>(&g_samples[0]));
  dma(kS0fcr) = 0;  // direct mode: one half-word per request, no FIFO threshold to wait for
  dma(kS0cr) = kCrPlHigh | kCrMsize16 | kCrPsize16 | kCrMinc | kCrCirc | kCrTcie | kCrHtie;
  dma(kS0cr) = dma(kS0cr) | kCrEn;
}

}  // namespace

const char* to_string(PressureAdcStatus status) {
  switch (status) {
    case PressureAdcStatus::kOk: return "ok";
    case PressureAdcStatus::kBadSensorParams: return "pressure sensor parameters invalid";
    case PressureAdcStatus::kBadRate: return "ADC sample rate not exact on TIM2 or above 100 kHz";
    case PressureAdcStatus::kBufferNotDmaReachable: return "ADC DMA buffer is not in SRAM";
  }
  return "unknown";
}

PressureAdcStatus PressureAdc::open(const PressureAdcSettings& settings) {
  for (const PressureSensorParams& p : settings.sensor) {
    if (validate(p) != PressureSensorStatus::kOk) return PressureAdcStatus::kBadSensorParams;
  }
  TimerDivision division;
  if (settings.sample_rate_hz > 100'000 ||
      !timer_division(kApb1TimerClockHz, settings.sample_rate_hz, 0xFFFFFFFFU, &division))
    return PressureAdcStatus::kBadRate;
  const auto address = static_cast<uint32_t>(reinterpret_cast<uintptr_t>(&g_samples[0]));
  if (address < kSramStart || address + sizeof g_samples > kSramEnd) return PressureAdcStatus::kBufferNotDmaReachable;
  settings_ = settings;
  g_adc = this;

  gpio::configure(pins::kPressure0, gpio::Mode::kAnalog);
  gpio::configure(pins::kPressure1, gpio::Mode::kAnalog);
  rcc::enable(rcc::ahb1enr(), rcc::kDma2En);
  rcc::enable(rcc::apb2enr(), rcc::kAdc1En);
  rcc::enable(rcc::apb1enr(), rcc::kTim2En);

  stream_off();
  stream_on();
  nvic::set_priority(nvic::kDma2Stream0Irq, settings.dma_priority);
  nvic::enable(nvic::kDma2Stream0Irq);

  reg(kAdcCcr) = (reg(kAdcCcr) & ~(3U << 16)) | kCcrAdcpreDiv4;
  adc(kAdcCr1) = kCr1Scan;  // 12-bit, no interrupts: the DMA does the work
  adc(kAdcSmpr1) = (kSmp84Cycles << (3U * (pins::kPressure0AdcChannel - 10U))) |
                   (kSmp84Cycles << (3U * (pins::kPressure1AdcChannel - 10U)));
  adc(kAdcSqr1) = (kChannels - 1U) << 20;  // L: two conversions
  adc(kAdcSqr3) = pins::kPressure0AdcChannel | (static_cast<uint32_t>(pins::kPressure1AdcChannel) << 5);
  adc(kAdcCr2) = kCr2ExtenRising | kCr2ExtselTim2Trgo | kCr2Dds | kCr2Dma | kCr2Adon;

  reg(kTim2 + kTimCr1) = 0;
  reg(kTim2 + kTimPsc) = division.prescaler - 1U;
  reg(kTim2 + kTimArr) = division.period - 1U;
  reg(kTim2 + kTimCr2) = kTimMmsUpdate;
  reg(kTim2 + kTimEgr) = 1U;
  reg(kTim2 + kTimCr1) = 1U;  // CEN
  open_ = true;
  return PressureAdcStatus::kOk;
}

void PressureAdc::restart_dma() {
  // RM0090 (ADC, DMA overrun): the DMA stops at an overrun; re-arm the stream, clear OVR, and the next trigger
  // restarts the scan.
  ++overruns_;
  adc(kAdcCr2) = adc(kAdcCr2) & ~kCr2Dma;
  stream_off();
  stream_on();
  adc(kAdcSr) = adc(kAdcSr) & ~kSrOvr;
  adc(kAdcCr2) = adc(kAdcCr2) | kCr2Dma;
}

void PressureAdc::read(float pressure_kPa[2], bool* fresh) {
  *fresh = false;
  if (!open_) return;
  if ((adc(kAdcSr) & kSrOvr) != 0U) restart_dma();
  const uint32_t halves = half_buffers_;
  const bool new_scans = halves != last_half_buffers_;
  last_half_buffers_ = halves;
  bool plausible = true;
  for (size_t ch = 0; ch < kChannels; ++ch) {
    const float counts = mean_channel_counts(g_samples, kScans, kChannels, ch);
    const PressureReading r = pressure_from_counts(settings_.sensor[ch], counts);
    pressure_kPa[ch] = r.pressure_kPa;
    plausible = plausible && r.plausible;
  }
  if (!plausible) ++implausible_;
  *fresh = new_scans && plausible;
}

PressureAdcCounters PressureAdc::counters() const {
  PressureAdcCounters c;
  c.half_buffers = half_buffers_;
  c.overruns = overruns_;
  c.implausible = implausible_;
  return c;
}

void PressureAdc::on_dma_interrupt() {
  const uint32_t flags = dma(kDmaLisr) & kStream0Flags;
  dma(kDmaLifcr) = flags;
  if ((flags & (kHtif0 | kTcif0)) != 0U) half_buffers_ = half_buffers_ + 1U;
}

}  // namespace softjoint::board

extern "C" void DMA2_Stream0_IRQHandler() {
  if (softjoint::board::g_adc != nullptr) softjoint::board::g_adc->on_dma_interrupt();
}
