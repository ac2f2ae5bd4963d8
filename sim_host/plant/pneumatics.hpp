#pragma once
// The gas laws of the plant, as free functions so that each can be tested on its own (PLANT.md, "Valve"
// and "Bladder"). Pressures here are ABSOLUTE Pa; volumes m^3; mass flow kg/s.

namespace softjoint::sim {

// ISO 6358 flow function phi(r) of the downstream/upstream pressure ratio r in [0, 1]:
// 1 when choked (r <= b), the elliptic subsonic branch up to r_lin, then linear to 0 at r = 1 (the elliptic
// branch has an infinite slope at r = 1, which would make the ODE stiff for nothing).
double iso6358_phi(double r, double critical_ratio, double linear_ratio);

struct OrificeParams {
  double conductance_m3_per_s_Pa;  // C (already scaled by the opening)
  double critical_ratio;           // b
  double linear_ratio;             // r_lin
  double reference_density_kg_per_m3;
  double reference_temperature_K;
  double upstream_temperature_K;
};

// Signed mass flow from side a to side b: positive when p_a > p_b, negative (reverse flow) otherwise.
double orifice_mass_flow(const OrificeParams& o, double p_a_abs_Pa, double p_b_abs_Pa);

// Deadband: fill and vent fractions of the spool position s in [-1, 1].
double fill_fraction(double spool, double deadband);
double vent_fraction(double spool, double deadband);

}  // namespace softjoint::sim
