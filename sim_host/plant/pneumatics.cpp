#include "pneumatics.hpp"

#include <algorithm>
#include <cmath>

namespace softjoint::sim {

double iso6358_phi(double r, double b, double r_lin) {
  if (r <= b) return 1.0;
  if (r >= 1.0) return 0.0;
  auto elliptic = [b](double x) {
    const double q = (x - b) / (1.0 - b);
    return std::sqrt(std::max(0.0, 1.0 - q * q));
  };
  if (r <= r_lin) return elliptic(r);
  return elliptic(r_lin) * (1.0 - r) / (1.0 - r_lin);
}

double orifice_mass_flow(const OrificeParams& o, double p_a, double p_b) {
  if (o.conductance_m3_per_s_Pa <= 0.0) return 0.0;
  const bool forward = p_a >= p_b;
  const double up = forward ? p_a : p_b;
  const double down = forward ? p_b : p_a;
  if (up <= 0.0) return 0.0;
  const double phi = iso6358_phi(down / up, o.critical_ratio, o.linear_ratio);
  const double mdot = o.conductance_m3_per_s_Pa * o.reference_density_kg_per_m3 * up *
                      std::sqrt(o.reference_temperature_K / o.upstream_temperature_K) * phi;
  return forward ? mdot : -mdot;
}

double fill_fraction(double spool, double deadband) { return std::max(0.0, (spool - deadband) / (1.0 - deadband)); }
double vent_fraction(double spool, double deadband) { return std::max(0.0, (-spool - deadband) / (1.0 - deadband)); }

}  // namespace softjoint::sim
