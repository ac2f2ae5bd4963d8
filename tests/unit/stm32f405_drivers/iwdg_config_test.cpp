// timeout = 4 * 2^PR * (RLR + 1) / f_LSI (RM0090 21.3.3), worked by hand at the nominal 32 kHz.
#include "iwdg_config.hpp"

#include "softjoint_fw/app/watchdog_timeout.hpp"

#include <gtest/gtest.h>

namespace sb = softjoint::board;

namespace {

sb::IwdgSettings settings_for(uint32_t timeout_us) {
  sb::IwdgSettings s;
  EXPECT_EQ(sb::compute_iwdg_settings(timeout_us, sb::kLsiNominalHz, &s), sb::IwdgStatus::kOk) << timeout_us;
  return s;
}

}  // namespace

TEST(Stm32Iwdg, HandComputedSettings) {
  sb::IwdgSettings s = settings_for(100'000);  // 100 ms * 32 kHz / 4 = 800 counts
  EXPECT_EQ(s.prescaler_code, 0u);
  EXPECT_EQ(s.divider, 4u);
  EXPECT_EQ(s.reload, 799u);
  s = settings_for(500'000);  // 4000 counts at /4 still fit in 12 bits
  EXPECT_EQ(s.prescaler_code, 0u);
  EXPECT_EQ(s.reload, 3999u);
  s = settings_for(1'000'000);  // 8000 at /4 do not; 4000 at /8
  EXPECT_EQ(s.prescaler_code, 1u);
  EXPECT_EQ(s.divider, 8u);
  EXPECT_EQ(s.reload, 3999u);
  s = settings_for(32'768'000);  // the longest: 4096 counts at /256
  EXPECT_EQ(s.prescaler_code, 6u);
  EXPECT_EQ(s.reload, 4095u);
  s = settings_for(100);  // 0.8 counts rounds to 1
  EXPECT_EQ(s.reload, 0u);
}

TEST(Stm32Iwdg, TimeoutAcrossTheLsiSpread) {
  const sb::IwdgSettings s = settings_for(1'000'000);
  EXPECT_EQ(sb::iwdg_timeout_us(s, sb::kLsiNominalHz), 1'000'000u);
  EXPECT_EQ(sb::iwdg_timeout_us(s, sb::kLsiMinHz), 1'882'352u);  // 32000 / 17 ms
  EXPECT_EQ(sb::iwdg_timeout_us(s, sb::kLsiMaxHz), 680'851u);
  EXPECT_EQ(sb::iwdg_timeout_us(s, 0), 0u);
}

TEST(Stm32Iwdg, RefusesImpossibleTimeouts) {
  sb::IwdgSettings s;
  EXPECT_EQ(sb::compute_iwdg_settings(40'000'000, sb::kLsiNominalHz, &s), sb::IwdgStatus::kTooLong);
  EXPECT_EQ(sb::compute_iwdg_settings(50, sb::kLsiNominalHz, &s), sb::IwdgStatus::kTooShort);
  EXPECT_EQ(sb::compute_iwdg_settings(1000, 0, &s), sb::IwdgStatus::kBadLsi);
  EXPECT_STRNE(sb::to_string(sb::IwdgStatus::kTooLong), "unknown");
}

// The board's IWDG comes from the one timeout every board uses (the mps2_an386's CMSDK watchdog resets at the same
// 50 ms): 400 counts at /4, and even at the fastest LSI many 1 ms ticks must be lost before it fires.
TEST(Stm32Iwdg, TheBoardTimeoutIsTheSharedOne) {
  const sb::IwdgSettings s = settings_for(softjoint::fw::app::kWatchdogTimeout_us);
  EXPECT_EQ(s.prescaler_code, 0u);
  EXPECT_EQ(s.reload, 399u);
  EXPECT_EQ(sb::iwdg_timeout_us(s, sb::kLsiNominalHz), softjoint::fw::app::kWatchdogTimeout_us);
  EXPECT_GE(sb::iwdg_timeout_us(s, sb::kLsiMaxHz), 30'000u);
}
