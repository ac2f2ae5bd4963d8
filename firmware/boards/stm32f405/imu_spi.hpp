#pragma once
// The IMU: a TDK ICM-42688-P on SPI1 (PB3/PB4/PB5, CS on PC4, INT1 data ready on PC5). SPI mode 3, 8-bit,
// 84 MHz / 16 = 5.25 MHz (the part takes 24 MHz; slower keeps the board's long IMU cable honest). Polled
// transfers from the inner tick: one 1-byte status read and, with new data, a 12-byte burst (~30 us).
// Register values and conversions: portable/icm42688_convert.hpp. SPI registers: RM0090 28.5.

#include <cstdint>

#include "icm42688_convert.hpp"
#include "softjoint/estimation/imu_sample.hpp"
#include "softjoint/hal/clock.hpp"

namespace softjoint::board {

enum class ImuStatus : uint8_t {
  kOk = 0,
  kBadConfig,    // icm42688::validate refused the configuration
  kNoDevice,     // WHO_AM_I read 0x00 or 0xFF: nothing drives MISO (unplugged, no power)
  kWrongDevice,  // WHO_AM_I is something else: another part is fitted
  kSpiTimeout,   // the SPI never finished a byte (peripheral clock or pins wrong)
  kNotOpen,
};

const char* to_string(ImuStatus status);

struct ImuCounters {
  uint32_t samples = 0;        // fresh samples read
  uint32_t not_ready = 0;      // reads with no new data since the last one
  uint32_t invalid = 0;        // data registers still at -32768 (sensor starting)
  uint32_t spi_timeouts = 0;
};

class ImuSpi {
 public:
  explicit ImuSpi(const hal::Clock* clock) : clock_(clock) {}

  // Soft reset, WHO_AM_I check, ranges and rate, data-ready on INT1, both sensors in low-noise mode.
  ImuStatus open(const icm42688::Config& config);
  ImuStatus status() const { return status_; }
  uint8_t who_am_i() const { return who_am_i_; }

  // The latest sample in the link frame; *fresh when the part had a new valid one since the last read.
  void read(estimation::ImuSample* sample, bool* fresh);
  const ImuCounters& counters() const { return counters_; }

 private:
  bool transfer(const uint8_t* tx, uint8_t* rx, int count);
  bool write_register(uint8_t address, uint8_t value);
  bool read_registers(uint8_t address, uint8_t* out, int count);
  void wait_us(uint32_t us) const;

  const hal::Clock* clock_;
  icm42688::Config config_;
  ImuStatus status_ = ImuStatus::kNotOpen;
  uint8_t who_am_i_ = 0;
  estimation::ImuSample last_;
  ImuCounters counters_;
};

}  // namespace softjoint::board
