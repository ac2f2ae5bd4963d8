#pragma once
// Independent watchdog settings from a timeout (RM0090 21.3): the IWDG counts the LSI (32 kHz nominal, 17..47 kHz
// over process and temperature, DS8626) through a prescaler /4 .. /256 (IWDG_PR 0..6) down from IWDG_RLR
// (12 bits) + 1, so timeout = 4 * 2^PR * (RLR + 1) / f_LSI. Pure arithmetic (host-tested).

#include <cstdint>

namespace softjoint::board {

inline constexpr uint32_t kLsiNominalHz = 32'000;
inline constexpr uint32_t kLsiMinHz = 17'000;
inline constexpr uint32_t kLsiMaxHz = 47'000;

struct IwdgSettings {
  uint32_t prescaler_code = 0;  // IWDG_PR value, 0..6
  uint32_t divider = 4;         // 4 << prescaler_code
  uint32_t reload = 0;          // IWDG_RLR value, 0..4095
};

enum class IwdgStatus : uint8_t {
  kOk = 0,
  kBadLsi,     // lsi_hz is 0
  kTooShort,   // the timeout is below one count at /4
  kTooLong,    // the timeout needs more than 4096 counts at /256
};

const char* to_string(IwdgStatus status);

// The finest prescaler that reaches timeout_us, and the reload nearest to it (round half up).
IwdgStatus compute_iwdg_settings(uint32_t timeout_us, uint32_t lsi_hz, IwdgSettings* settings);

// The timeout the settings give with an LSI of lsi_hz, in microseconds (rounded down).
uint32_t iwdg_timeout_us(const IwdgSettings& settings, uint32_t lsi_hz);

}  // namespace softjoint::board
