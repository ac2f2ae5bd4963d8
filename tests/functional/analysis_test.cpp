#include "analysis.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "json_writer.hpp"

namespace softjoint::experiments {
namespace {

TEST(Analysis, ErrorAfterReachStartsAtTheFirstSampleInsideTheBand) {
  Series s;
  // Segment 1 (goal 1): 0, 0.5, 0.95 (reached), 1.2, 1.0; segment 2 (goal 0): 1.0, 0.8 ... never within 0.1.
  const double theta[] = {0.0, 0.5, 0.95, 1.2, 1.0, 1.0, 0.8, 0.5};
  const double goal[] = {1, 1, 1, 1, 1, 0, 0, 0};
  for (int i = 0; i < 8; ++i) {
    s.t_s.push_back(i * 0.1);
    s.goal_rad.push_back(goal[i]);
    s.theta_rad.push_back(theta[i]);
  }
  const ReachResult r = error_after_reach(s, 0.1);
  EXPECT_EQ(r.segments, 2u);
  EXPECT_EQ(r.not_reached, 1u);
  ASSERT_EQ(r.per_segment_max_error_rad.size(), 1u);
  EXPECT_NEAR(r.max_error_rad, 0.2, 1e-12);
}

TEST(Analysis, SineFitRecoversAmplitudePhaseAndOffset) {
  std::vector<double> t, y;
  for (int i = 0; i < 2000; ++i) {
    t.push_back(i * 0.001);
    y.push_back(0.3 * std::sin(2.0 * 3.14159265358979323846 * 2.0 * t.back() - 0.4) + 0.1);
  }
  SineFit f;
  ASSERT_TRUE(fit_sine(t, y, 2.0, &f));
  EXPECT_NEAR(f.amplitude, 0.3, 1e-9);
  EXPECT_NEAR(f.phase_rad, -0.4, 1e-9);
  EXPECT_NEAR(f.offset, 0.1, 1e-9);
  EXPECT_FALSE(fit_sine({0.0, 1.0}, {0.0, 1.0}, 1.0, &f));
  // All samples at the same phase: the fit is singular.
  EXPECT_FALSE(fit_sine({0.0, 1.0, 2.0, 3.0}, {1.0, 1.0, 1.0, 1.0}, 1.0, &f));
}

closed_loop::RunLog log_of(const std::vector<double>& theta) {
  closed_loop::RunLog log;
  for (std::size_t i = 0; i < theta.size(); ++i) {
    closed_loop::LogRow r;
    r.t_s = 0.1 * static_cast<double>(i);
    r.theta_rad = theta[i];
    log.rows.push_back(r);
  }
  return log;
}

TEST(Analysis, DeviationPeakAndRecovery) {
  const auto log = log_of({0.0, 0.0, 0.3, -0.5, 0.2, 0.05, 0.0, 0.0});
  const Deviation d = deviation_after(log, 0.15, 1.0, 0.0, 0.1);
  EXPECT_NEAR(d.peak_rad, 0.5, 1e-12);
  ASSERT_TRUE(d.recovery_s.has_value());
  EXPECT_NEAR(*d.recovery_s, 0.4 - 0.15, 1e-12);  // last sample outside: t = 0.4
  const Deviation still_out = deviation_after(log_of({0.0, 0.5, 0.5}), 0.0, 1.0, 0.0, 0.1);
  EXPECT_FALSE(still_out.recovery_s.has_value());
  const Deviation never_out = deviation_after(log_of({0.0, 0.05}), 0.0, 1.0, 0.0, 0.1);
  EXPECT_EQ(never_out.recovery_s.value_or(-1.0), 0.0);
}

TEST(Analysis, MeanThetaOverAWindow) {
  const auto log = log_of({1.0, 2.0, 3.0, 4.0});
  EXPECT_NEAR(mean_theta(log, 0.05, 0.25).value_or(0.0), 2.5, 1e-12);
  EXPECT_FALSE(mean_theta(log, 5.0, 6.0).has_value());
}

TEST(Analysis, JsonNestsAndWritesNullForMissingValues) {
  JsonObject inner;
  inner.number("rise_s", 0.5).number("settling_s", std::nullopt).number("nan", NAN);
  JsonObject outer;
  outer.text("name", "a\"b").object("mpc4", inner).boolean("ok", true).integer("n", 3).numbers("v", {1.0, NAN});
  const std::string s = outer.dump();
  EXPECT_NE(s.find("\"name\": \"a\\\"b\""), std::string::npos);
  EXPECT_NE(s.find("\"rise_s\": 0.5"), std::string::npos);
  EXPECT_NE(s.find("\"settling_s\": null"), std::string::npos);
  EXPECT_NE(s.find("\"nan\": null"), std::string::npos);
  EXPECT_NE(s.find("\"v\": [1, null]"), std::string::npos);
  EXPECT_NE(s.find("\"ok\": true"), std::string::npos);
  EXPECT_EQ(JsonObject().dump(), "{}");
  EXPECT_EQ(json_escape("x\ny"), "\"x\\ny\"");
}

}  // namespace
}  // namespace softjoint::experiments
