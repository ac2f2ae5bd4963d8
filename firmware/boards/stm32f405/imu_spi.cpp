#include "imu_spi.hpp"

#include "board.hpp"
#include "gpio.hpp"
#include "pins.hpp"
#include "rcc.hpp"

namespace softjoint::board {
namespace {

constexpr uint32_t kSpi1 = 0x40013000U;
constexpr uint32_t kCr1 = 0x00U;
constexpr uint32_t kSr = 0x08U;
constexpr uint32_t kDr = 0x0CU;
constexpr uint32_t kCr1Cpha = 1U << 0;
constexpr uint32_t kCr1Cpol = 1U << 1;
constexpr uint32_t kCr1Mstr = 1U << 2;
constexpr uint32_t kCr1BrDiv16 = 3U << 3;
constexpr uint32_t kCr1Spe = 1U << 6;
constexpr uint32_t kCr1Ssi = 1U << 8;
constexpr uint32_t kCr1Ssm = 1U << 9;  // NSS in software: CS is a plain GPIO
constexpr uint32_t kSrRxne = 1U << 0;
constexpr uint32_t kSrTxe = 1U << 1;
constexpr uint32_t kSrBsy = 1U << 7;
// A byte at 5.25 MHz takes 1.5 us = ~260 CPU cycles; this many polls is far more than that.
constexpr int kBytePolls = 10'000;

volatile uint32_t& spi(uint32_t offset) { return reg(kSpi1 + offset); }

bool wait_flag(uint32_t flag, bool set) {
  for (int i = 0; i < kBytePolls; ++i) {
    if (((spi(kSr) & flag) != 0U) == set) return true;
  }
  return false;
}

}  // namespace

const char* to_string(ImuStatus status) {
  switch (status) {
    case ImuStatus::kOk: return "ok";
    case ImuStatus::kBadConfig: return "IMU configuration invalid";
    case ImuStatus::kNoDevice: return "no IMU answers on SPI1 (WHO_AM_I 0x00/0xFF)";
    case ImuStatus::kWrongDevice: return "SPI1 device is not an ICM-42688-P (WHO_AM_I != 0x47)";
    case ImuStatus::kSpiTimeout: return "SPI1 transfer timed out";
    case ImuStatus::kNotOpen: return "IMU not opened";
  }
  return "unknown";
}

void ImuSpi::wait_us(uint32_t us) const {
  if (clock_ == nullptr) return;
  const int64_t end = clock_->now_ns() + static_cast<int64_t>(us) * 1000;
  while (clock_->now_ns() < end) {
  }
}

bool ImuSpi::transfer(const uint8_t* tx, uint8_t* rx, int count) {
  gpio::write(pins::kImuCs, false);
  bool ok = true;
  for (int i = 0; i < count && ok; ++i) {
    ok = wait_flag(kSrTxe, true);
    if (!ok) break;
    *reinterpret_cast<volatile uint8_t*>(kSpi1 + kDr) = tx != nullptr ? tx[i] : 0U;
    ok = wait_flag(kSrRxne, true);
    const uint8_t byte = *reinterpret_cast<volatile uint8_t*>(kSpi1 + kDr);
    if (rx != nullptr) rx[i] = byte;
  }
  ok = ok && wait_flag(kSrBsy, false);
  gpio::write(pins::kImuCs, true);
  if (!ok) ++counters_.spi_timeouts;
  return ok;
}

bool ImuSpi::write_register(uint8_t address, uint8_t value) {
  const uint8_t tx[2] = {static_cast<uint8_t>(address & 0x7FU), value};
  return transfer(tx, nullptr, 2);
}

bool ImuSpi::read_registers(uint8_t address, uint8_t* out, int count) {
  uint8_t tx[1 + icm42688::kBurstBytes] = {};
  uint8_t rx[1 + icm42688::kBurstBytes] = {};
  if (count > icm42688::kBurstBytes) return false;
  tx[0] = static_cast<uint8_t>(address | icm42688::kSpiRead);
  if (!transfer(tx, rx, count + 1)) return false;
  for (int i = 0; i < count; ++i) out[i] = rx[i + 1];
  return true;
}

ImuStatus ImuSpi::open(const icm42688::Config& config) {
  if (icm42688::validate(config) != icm42688::ConfigStatus::kOk) return status_ = ImuStatus::kBadConfig;
  config_ = config;
  gpio::write(pins::kImuCs, true);
  gpio::configure(pins::kImuCs, gpio::Mode::kOutput);
  gpio::configure(pins::kImuDataReady, gpio::Mode::kInput, gpio::Pull::kDown);
  gpio::configure(pins::kSpiSck, gpio::Mode::kAlternate);
  gpio::configure(pins::kSpiMiso, gpio::Mode::kAlternate, gpio::Pull::kUp);  // unplugged reads 0xFF
  gpio::configure(pins::kSpiMosi, gpio::Mode::kAlternate);
  rcc::enable(rcc::apb2enr(), rcc::kSpi1En);
  spi(kCr1) = kCr1Cpha | kCr1Cpol | kCr1Mstr | kCr1BrDiv16 | kCr1Ssi | kCr1Ssm;
  spi(kCr1) = spi(kCr1) | kCr1Spe;

  // Soft reset, then the datasheet's 1 ms before the next register access.
  if (!write_register(icm42688::kRegBankSel, 0) ||
      !write_register(icm42688::kRegDeviceConfig, 0x01)) return status_ = ImuStatus::kSpiTimeout;
  wait_us(1000);
  if (!read_registers(icm42688::kRegWhoAmI, &who_am_i_, 1)) return status_ = ImuStatus::kSpiTimeout;
  if (who_am_i_ == 0x00U || who_am_i_ == 0xFFU) return status_ = ImuStatus::kNoDevice;
  if (who_am_i_ != icm42688::kWhoAmIValue) return status_ = ImuStatus::kWrongDevice;

  const bool ok =
      write_register(icm42688::kRegIntConfig, icm42688::kIntConfigPushPullActiveHigh) &&
      write_register(icm42688::kRegIntConfig1, icm42688::kIntConfig1Default) &&
      write_register(icm42688::kRegGyroConfig0, icm42688::gyro_config0(config.gyro_range, config.rate)) &&
      write_register(icm42688::kRegAccelConfig0, icm42688::accel_config0(config.accel_range, config.rate)) &&
      write_register(icm42688::kRegIntSource0, icm42688::kIntSource0DataReady) &&
      write_register(icm42688::kRegPwrMgmt0, icm42688::kPwrMgmt0LowNoise);
  if (!ok) return status_ = ImuStatus::kSpiTimeout;
  // No register writes for 200 us after a PWR_MGMT0 change; the gyro's own start-up (~30 ms) shows up as
  // invalid samples that read() does not report as fresh.
  wait_us(200);
  return status_ = ImuStatus::kOk;
}

void ImuSpi::read(estimation::ImuSample* sample, bool* fresh) {
  *fresh = false;
  *sample = last_;
  if (status_ != ImuStatus::kOk) return;
  uint8_t int_status = 0;
  if (!read_registers(icm42688::kRegIntStatus, &int_status, 1)) return;
  if ((int_status & icm42688::kIntStatusDataReady) == 0U) {
    ++counters_.not_ready;
    return;
  }
  uint8_t bytes[icm42688::kBurstBytes];
  if (!read_registers(icm42688::kRegAccelDataX1, bytes, icm42688::kBurstBytes)) return;
  const icm42688::RawSample raw = icm42688::parse_burst(bytes);
  if (!icm42688::is_valid(raw)) {
    ++counters_.invalid;
    return;
  }
  last_ = icm42688::to_link_sample(raw, config_);
  *sample = last_;
  *fresh = true;
  ++counters_.samples;
}

}  // namespace softjoint::board
