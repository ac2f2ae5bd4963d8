// The fits recover known parameters from synthetic data.
#include "fit.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace softjoint::sysid {
namespace {

TEST(SysidFit, NelderMeadFindsTheMinimumOfAValley) {
  auto f = [](const std::vector<double>& x) {
    return (x[0] - 1.5) * (x[0] - 1.5) + 10.0 * (x[1] + 0.5 - 0.3 * x[0]) * (x[1] + 0.5 - 0.3 * x[0]);
  };
  const std::vector<double> x = nelder_mead(f, {0.0, 0.0}, {0.5, 0.5}, 2000);
  EXPECT_NEAR(x[0], 1.5, 1e-4);
  EXPECT_NEAR(x[1], -0.05, 1e-4);
}

TEST(SysidFit, PressureModelIsRecoveredFromNoisyStepResponses) {
  std::vector<PressureSegment> segs;
  double seed = 0.3;
  for (double pd : {100.0, 40.0, 70.0}) {
    PressureSegment s{std::vector<double>(1500, pd), {}, 1e-3};
    s.p_kPa = simulate_pressure(12.0, 11.0, 60.0, s.pd_kPa, 1e-3);
    for (double& p : s.p_kPa) {
      seed = std::fmod(seed * 9301.0 + 0.49297, 1.0);  // small deterministic "noise"
      p += 0.2 * (seed - 0.5);
    }
    segs.push_back(s);
  }
  const PressureFit fit = fit_pressure_model(segs);
  EXPECT_NEAR(fit.a_per_s, 12.0, 0.1);
  EXPECT_NEAR(fit.b_per_s, 11.0, 0.1);
  EXPECT_LT(fit.rms_kPa, 0.1);
}

TEST(SysidFit, SimulatePressureIsTheExactFirstOrderResponse) {
  const std::vector<double> p = simulate_pressure(10.0, 10.0, 0.0, std::vector<double>(201, 50.0), 1e-3);
  EXPECT_DOUBLE_EQ(p[0], 0.0);
  EXPECT_NEAR(p[100], 50.0 * (1.0 - std::exp(-1.0)), 1e-9);  // one time constant, 0.1 s
  EXPECT_NEAR(p[200], 50.0 * (1.0 - std::exp(-2.0)), 1e-9);
}

TEST(SysidFit, TangentPlaneOfAQuadraticSurfaceAtTheOperatingPoint) {
  std::vector<SurfacePoint> pts;
  for (double p0 = 0.0; p0 <= 140.0; p0 += 17.5) {
    for (double p1 = 0.0; p1 <= 140.0; p1 += 17.5) {
      const double d0 = p0 - 70.0, d1 = p1 - 70.0;
      pts.push_back({p0, p1, 0.05 + 0.01 * d0 - 0.009 * d1 + 2e-5 * d0 * d0 - 1e-5 * d0 * d1});
    }
  }
  PlaneFit fit{};
  ASSERT_TRUE(fit_tangent_plane(pts, 70.0, 70.0, 35.0, &fit));
  EXPECT_EQ(fit.points, 25);
  EXPECT_NEAR(fit.alpha2_rad_per_kPa, 0.01, 1e-9);
  EXPECT_NEAR(fit.alpha3_rad_per_kPa, -0.009, 1e-9);
  EXPECT_NEAR(fit.alpha1_rad, 0.05 - 0.01 * 70.0 + 0.009 * 70.0, 1e-9);
  EXPECT_LT(fit.smooth_rms_rad, 1e-9);
  EXPECT_GT(fit.plane_rms_rad, 1e-3);  // the plane cannot follow the curvature
  EXPECT_FALSE(fit_tangent_plane(pts, 70.0, 70.0, 5.0, &fit));  // one point in the window
}

TEST(SysidFit, StaticStiffnessIsTheInverseSlope) {
  double k = 0.0, rms = 1.0;
  ASSERT_TRUE(fit_static_stiffness({-4, -2, 0, 2, 4}, {-0.2, -0.1, 0.0, 0.1, 0.2}, &k, &rms));
  EXPECT_NEAR(k, 20.0, 1e-9);
  EXPECT_NEAR(rms, 0.0, 1e-12);
  EXPECT_FALSE(fit_static_stiffness({1, 1}, {0.1, 0.2}, &k, &rms));  // no torque variation
  EXPECT_FALSE(fit_static_stiffness({-1, 1}, {0.1, -0.1}, &k, &rms));  // negative stiffness
}

TEST(SysidFit, AngleModelIsRecoveredFromSyntheticSteps) {
  std::vector<AngleSegment> segs;
  for (double d : {20.0, -30.0}) {
    AngleSegment s;
    s.dt_s = 1e-3;
    s.pd0.assign(2000, 70.0 + d);
    s.pd1.assign(2000, 70.0 - d);
    s.p0 = simulate_pressure(13.0, 13.0, 70.0, s.pd0, 1e-3);
    s.p1 = simulate_pressure(13.0, 13.0, 70.0, s.pd1, 1e-3);
    s.theta_rad.assign(2000, 0.1);
    s.thetadot0_rad_per_s = 0.0;
    s.theta_rad = simulate_angle(s, 0.009, -0.009, 180.0, 12.0);
    segs.push_back(s);
  }
  const AngleFit fit = fit_angle_model(segs, 0.009, -0.009);
  EXPECT_NEAR(fit.ks_over_i, 180.0, 1.0);
  EXPECT_NEAR(fit.kd_over_i, 12.0, 0.1);
  EXPECT_LT(fit.rms_rad, 1e-4);
}

// The equilibrium plane, thetaddot = (K_s/I)(c + alpha_2 P_0 + alpha_3 P_1 - theta) - (K_d/I) thetadot, each
// segment with its own plane offset c (the plane's error at that operating point). The truth is integrated
// independently of simulate_angle (RK4 on 10 substeps of each sample, pressures held), from rest on the plane;
// the fit has to find each segment's c from its settled end and then K_s/I, K_d/I from the transient.
TEST(SysidFit, EquilibriumPlaneModelIsRecoveredFromSyntheticSteps) {
  const double alpha2 = 0.009, alpha3 = -0.0085, ks = 450.0, kd = 38.0, dt = 1e-3;
  std::vector<AngleSegment> segs;
  const double steps_kPa[] = {20.0, -30.0, 10.0};
  const double offsets_rad[] = {0.05, -0.03, 0.0};  // +2.9, -1.7, 0 deg of plane error
  for (int i = 0; i < 3; ++i) {
    const double d = steps_kPa[i], c = offsets_rad[i];
    AngleSegment s;
    s.dt_s = dt;
    s.pd0.assign(2000, 70.0 + d);
    s.pd1.assign(2000, 70.0 - d);
    s.p0 = simulate_pressure(13.0, 13.0, 70.0, s.pd0, dt);
    s.p1 = simulate_pressure(13.0, 13.0, 70.0, s.pd1, dt);
    s.thetadot0_rad_per_s = 0.0;
    double th = c + alpha2 * 70.0 + alpha3 * 70.0, om = 0.0;
    for (size_t k = 0; k < s.p0.size(); ++k) {
      s.theta_rad.push_back(th);
      const double eq = c + alpha2 * s.p0[k] + alpha3 * s.p1[k];
      auto acc = [&](double t, double w) { return ks * (eq - t) - kd * w; };
      const double h = dt / 10.0;
      for (int j = 0; j < 10; ++j) {
        const double k1t = om, k1w = acc(th, om);
        const double k2t = om + 0.5 * h * k1w, k2w = acc(th + 0.5 * h * k1t, k2t);
        const double k3t = om + 0.5 * h * k2w, k3w = acc(th + 0.5 * h * k2t, k3t);
        const double k4t = om + h * k3w, k4w = acc(th + h * k3t, k4t);
        th += h / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
        om += h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
      }
    }
    segs.push_back(s);
  }
  const AngleFit fit = fit_angle_model(segs, alpha2, alpha3, AngleModel::kEquilibriumPlane);
  // Semi-implicit Euler at 1 kHz against the exact solution (wn dt = 0.021) costs a little in the damping:
  // measured K_s/I = 450.03, K_d/I = 38.20, RMS 5e-5 rad (Eq. 7 below: 7e-3 rad).
  EXPECT_NEAR(fit.ks_over_i, ks, 0.002 * ks);
  EXPECT_NEAR(fit.kd_over_i, kd, 0.015 * kd);
  EXPECT_LT(fit.rms_rad, 1e-4);
  // The structure matters: Eq. 7 (the torque from P_D - P) cannot describe these segments, whatever its pair.
  const AngleFit eq7 = fit_angle_model(segs, alpha2, alpha3, AngleModel::kPaperEq7);
  EXPECT_GT(eq7.rms_rad, 10.0 * fit.rms_rad);
}

}  // namespace
}  // namespace softjoint::sysid
