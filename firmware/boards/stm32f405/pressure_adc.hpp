#pragma once
// The two bladder pressure sensors: ADC1 scans IN10 (PC0) and IN11 (PC1) on every TIM2 TRGO (8 kHz), and DMA2
// stream 0 (channel 0) copies each result into a circular buffer of 8 scans in SRAM -- the last millisecond. The
// inner tick averages the whole buffer (8 samples per sensor: the mean of one tick period, which also halves the
// noise bandwidth) and converts it with PressureSensorParams (portable/pressure_scale.hpp).
//
// The buffer is in .bss, which the linker script places in SRAM: the DMA controllers cannot reach the CCM RAM
// where the stack is (RM0090 2.1, the bus matrix), so never put it on the stack; open() checks the address.
// Registers: RM0090 13.13 (ADC), 10.5 (DMA), 18.4 (TIM2).

#include <cstddef>
#include <cstdint>

#include "pressure_scale.hpp"

namespace softjoint::board {

struct PressureAdcSettings {
  PressureSensorParams sensor[2];
  uint32_t sample_rate_hz = 8'000;  // scans per second (TIM2 TRGO)
  uint32_t dma_priority = 2;        // NVIC priority of the half/complete interrupt that marks fresh data
};

enum class PressureAdcStatus : uint8_t {
  kOk = 0,
  kBadSensorParams,   // a PressureSensorParams failed validate()
  kBadRate,           // TIM2 cannot make the rate exactly, or it is above 100 kHz (2 conversions of ~5 us)
  kBufferNotDmaReachable,
};

const char* to_string(PressureAdcStatus status);

struct PressureAdcCounters {
  uint32_t half_buffers = 0;   // DMA half- and full-transfer events: 2 per buffer
  uint32_t overruns = 0;       // ADC overruns (the DMA missed a result) and their restarts
  uint32_t implausible = 0;    // reads where a sensor was outside its valid band
};

class PressureAdc {
 public:
  static constexpr size_t kScans = 8;
  static constexpr size_t kChannels = 2;

  PressureAdcStatus open(const PressureAdcSettings& settings);
  // The mean of the buffer. fresh: new scans arrived since the last read and both sensors are plausible.
  void read(float pressure_kPa[2], bool* fresh);
  PressureAdcCounters counters() const;
  // For the DMA interrupt.
  void on_dma_interrupt();

 private:
  void restart_dma();

  PressureAdcSettings settings_;
  bool open_ = false;
  uint32_t last_half_buffers_ = 0;
  volatile uint32_t half_buffers_ = 0;
  uint32_t overruns_ = 0;
  uint32_t implausible_ = 0;
};

}  // namespace softjoint::board
