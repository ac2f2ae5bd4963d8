#include "pneumatics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace softjoint::sim {
namespace {

OrificeParams orifice(double b) { return OrificeParams{1.5e-8, b, 0.995, 1.185, 293.15, 293.15}; }

TEST(Pneumatics, PhiIsOneWhenChokedEllipticWhenSubsonicAndZeroAtEqualPressure) {
  EXPECT_DOUBLE_EQ(iso6358_phi(0.1, 0.3, 0.995), 1.0);
  EXPECT_DOUBLE_EQ(iso6358_phi(0.3, 0.3, 0.995), 1.0);
  EXPECT_NEAR(iso6358_phi(0.65, 0.3, 0.995), std::sqrt(0.75), 1e-12);  // (r - b)/(1 - b) = 0.5
  EXPECT_DOUBLE_EQ(iso6358_phi(1.0, 0.3, 0.995), 0.0);
  // Continuous at the start of the linear tail, and non-increasing everywhere.
  EXPECT_NEAR(iso6358_phi(0.995 - 1e-9, 0.3, 0.995), iso6358_phi(0.995 + 1e-9, 0.3, 0.995), 1e-5);
  double prev = 1.0;
  for (double r = 0.0; r <= 1.0; r += 0.001) {
    const double phi = iso6358_phi(r, 0.3, 0.995);
    EXPECT_LE(phi, prev + 1e-12) << r;
    prev = phi;
  }
}

TEST(Pneumatics, ChokedFlowDoesNotDependOnDownstreamPressureSubsonicDoes) {
  const OrificeParams o = orifice(0.3);
  const double up = 273.7e3;
  const double choked_a = orifice_mass_flow(o, up, 0.10 * up);
  const double choked_b = orifice_mass_flow(o, up, 0.29 * up);
  EXPECT_DOUBLE_EQ(choked_a, choked_b);
  EXPECT_NEAR(choked_a, 1.5e-8 * 1.185 * up, 1e-12);  // C rho0 p_up
  const double subsonic = orifice_mass_flow(o, up, 0.8 * up);
  EXPECT_LT(subsonic, 0.75 * choked_a);
  EXPECT_GT(subsonic, 0.0);
}

TEST(Pneumatics, ReverseFlowIsNegativeAndZeroConductanceGivesNoFlow) {
  const OrificeParams o = orifice(0.3);
  EXPECT_DOUBLE_EQ(orifice_mass_flow(o, 150e3, 200e3), -orifice_mass_flow(o, 200e3, 150e3));
  OrificeParams closed = o;
  closed.conductance_m3_per_s_Pa = 0.0;
  EXPECT_DOUBLE_EQ(orifice_mass_flow(closed, 200e3, 100e3), 0.0);
}

TEST(Pneumatics, DeadbandFractions) {
  EXPECT_DOUBLE_EQ(fill_fraction(0.04, 0.05), 0.0);
  EXPECT_DOUBLE_EQ(vent_fraction(-0.04, 0.05), 0.0);
  EXPECT_DOUBLE_EQ(fill_fraction(1.0, 0.05), 1.0);
  EXPECT_DOUBLE_EQ(vent_fraction(-1.0, 0.05), 1.0);
  EXPECT_NEAR(fill_fraction(0.525, 0.05), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(fill_fraction(-0.5, 0.05), 0.0);
  EXPECT_DOUBLE_EQ(vent_fraction(0.5, 0.05), 0.0);
}

}  // namespace
}  // namespace softjoint::sim
