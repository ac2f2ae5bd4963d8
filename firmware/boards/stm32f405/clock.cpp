// Clock tree of the stm32f405 (RM0090 section 6): HSE 8 MHz -> PLL (M = 8, N = 336, P = 2, Q = 7)
//   VCO input 1 MHz (the recommended 1-2 MHz, lowest jitter at 2 but 1 MHz divides evenly), VCO 336 MHz,
//   SYSCLK = 336 / 2 = 168 MHz, USB/SDIO clock = 336 / 7 = 48 MHz.
// AHB /1 (168 MHz), APB1 /4 (42 MHz), APB2 /2 (84 MHz). Voltage scale 1 (needed above 144 MHz), flash 5 wait states
// (2.7-3.6 V at 168 MHz), prefetch and both caches on.
// Every wait is bounded: without a crystal the board still boots, on HSI, and says so (clock_status()).

#include "board.hpp"

namespace softjoint::board {
namespace {

constexpr std::uint32_t kRcc = 0x40023800U;
constexpr std::uint32_t kRccCr = kRcc + 0x00U;
constexpr std::uint32_t kRccPllcfgr = kRcc + 0x04U;
constexpr std::uint32_t kRccCfgr = kRcc + 0x08U;
constexpr std::uint32_t kRccApb1enr = kRcc + 0x40U;
constexpr std::uint32_t kPwrCr = 0x40007000U;
constexpr std::uint32_t kFlashAcr = 0x40023C00U;

constexpr std::uint32_t kCrHseOn = 1U << 16;
constexpr std::uint32_t kCrHseRdy = 1U << 17;
constexpr std::uint32_t kCrPllOn = 1U << 24;
constexpr std::uint32_t kCrPllRdy = 1U << 25;
constexpr std::uint32_t kApb1PwrEn = 1U << 28;
constexpr std::uint32_t kPwrVosScale1 = 1U << 14;

constexpr std::uint32_t kPllM = 8;
constexpr std::uint32_t kPllN = 336;
constexpr std::uint32_t kPllP = 2;
constexpr std::uint32_t kPllQ = 7;
static_assert(kHseHz / kPllM * kPllN / kPllP == kSystemClockHz, "PLL does not give SYSCLK");
static_assert(kHseHz / kPllM * kPllN / kPllQ == 48'000'000, "PLL Q does not give the 48 MHz USB clock");
constexpr std::uint32_t kPllcfgr = kPllM | (kPllN << 6) | (((kPllP / 2) - 1) << 16) | (1U << 22) /* PLLSRC=HSE */ |
                                   (kPllQ << 24);

constexpr std::uint32_t kCfgrSwMask = 0x3U;
constexpr std::uint32_t kCfgrSwPll = 0x2U;
constexpr std::uint32_t kCfgrSwsPll = 0x2U << 2;
constexpr std::uint32_t kCfgrSwsMask = 0x3U << 2;
constexpr std::uint32_t kCfgrPpre1Div4 = 0x5U << 10;
constexpr std::uint32_t kCfgrPpre2Div2 = 0x4U << 13;
constexpr std::uint32_t kCfgrPrescalerMask = (0xFU << 4) | (0x7U << 10) | (0x7U << 13);

constexpr std::uint32_t kFlashLatency5 = 5U;
constexpr std::uint32_t kFlashPrefetchAndCaches = (1U << 8) | (1U << 9) | (1U << 10);

// HSE start-up is specified at 2 ms typical; at 16 MHz HSI this many polls is well over 10 ms.
constexpr std::uint32_t kReadyPolls = 200'000;

ClockStatus g_status = ClockStatus::kHseFailedOnHsi;

bool wait_for(std::uint32_t address, std::uint32_t mask, std::uint32_t value) {
  for (std::uint32_t i = 0; i < kReadyPolls; ++i) {
    if ((reg(address) & mask) == value) return true;
  }
  return false;
}

}  // namespace

ClockStatus clock_init() {
  reg(kRccCr) |= kCrHseOn;
  if (!wait_for(kRccCr, kCrHseRdy, kCrHseRdy)) {
    reg(kRccCr) &= ~kCrHseOn;
    return g_status = ClockStatus::kHseFailedOnHsi;
  }
  reg(kRccApb1enr) |= kApb1PwrEn;
  const std::uint32_t enabled = reg(kRccApb1enr);  // read back: the enable takes effect before PWR is touched
  (void)enabled;
  reg(kPwrCr) |= kPwrVosScale1;
  // Wait states before the clock goes up, never after.
  reg(kFlashAcr) = kFlashLatency5 | kFlashPrefetchAndCaches;
  reg(kRccCfgr) = (reg(kRccCfgr) & ~kCfgrPrescalerMask) | kCfgrPpre1Div4 | kCfgrPpre2Div2;
  reg(kRccPllcfgr) = kPllcfgr;
  reg(kRccCr) |= kCrPllOn;
  if (!wait_for(kRccCr, kCrPllRdy, kCrPllRdy)) {
    reg(kRccCr) &= ~kCrPllOn;
    return g_status = ClockStatus::kPllFailedOnHsi;
  }
  reg(kRccCfgr) = (reg(kRccCfgr) & ~kCfgrSwMask) | kCfgrSwPll;
  if (!wait_for(kRccCfgr, kCfgrSwsMask, kCfgrSwsPll)) return g_status = ClockStatus::kPllFailedOnHsi;
  return g_status = ClockStatus::kPll168MHzFromHse;
}

ClockStatus clock_status() { return g_status; }

}  // namespace softjoint::board
