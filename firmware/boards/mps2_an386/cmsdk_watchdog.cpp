#include "cmsdk_watchdog.hpp"

extern "C" std::uint32_t __reset_record[];  // mps2_an386.ld: 4 words at the end of RAM, outside every section

namespace softjoint::board::watchdog {
namespace {

struct CmsdkWatchdogRegs {
  volatile std::uint32_t load;     // 0x000
  volatile std::uint32_t value;    // 0x004
  volatile std::uint32_t control;  // 0x008 bit 0 INTEN (also runs the counter), bit 1 RESEN
  volatile std::uint32_t intclr;   // 0x00C write: clear the interrupt, reload
  volatile std::uint32_t ris;      // 0x010
  volatile std::uint32_t mis;      // 0x014 masked interrupt status
};
CmsdkWatchdogRegs& regs() { return *reinterpret_cast<CmsdkWatchdogRegs*>(0x40008000U); }
volatile std::uint32_t& lock() { return *reinterpret_cast<volatile std::uint32_t*>(0x40008C00U); }
constexpr std::uint32_t kUnlock = 0x1ACCE551U;
constexpr std::uint32_t kControlIntEn = 1U << 0;
constexpr std::uint32_t kControlResEn = 1U << 1;

// The record: a magic word, the cause and a check word, so that whatever RAM holds at power-on on hardware reads
// as "no record".
constexpr std::uint32_t kMagic = 0x534A5243U;  // "SJRC"
volatile std::uint32_t* record() { return __reset_record; }

bool g_started = false;

}  // namespace

void start(std::uint32_t timeout_us) {
  lock() = kUnlock;
  regs().load = load_for(timeout_us);
  regs().intclr = 1U;
  regs().control = kControlIntEn | kControlResEn;
  lock() = 0U;
  g_started = true;
}

bool started() { return g_started; }

void kick() {
  if (!g_started) return;
  lock() = kUnlock;
  regs().intclr = 1U;
  lock() = 0U;
}

bool note_expiry() {
  if ((regs().mis & 1U) == 0U) return false;
  const std::uint32_t cause = static_cast<std::uint32_t>(protocol::ResetCause::kWatchdog);
  record()[0] = kMagic;
  record()[1] = cause;
  record()[2] = ~(kMagic ^ cause);
  return true;
}

protocol::ResetCause take_reset_cause() {
  const std::uint32_t magic = record()[0];
  const std::uint32_t cause = record()[1];
  const std::uint32_t check = record()[2];
  record()[0] = 0U;
  record()[1] = 0U;
  record()[2] = 0U;
  if (magic != kMagic || check != ~(kMagic ^ cause) || cause >= protocol::kResetCauseCount) {
    return protocol::ResetCause::kPowerOn;
  }
  return static_cast<protocol::ResetCause>(cause);
}

}  // namespace softjoint::board::watchdog
