#pragma once
// Static and small-signal measurements of the plant with the bladder pressures held exactly by the ideal
// pressure source (Plant::set_ideal_pressure): PLANT.md's nominal checks. Used by the physics tests and by
// the softjoint_plant_checks tool that prints them.

#include "plant_params.hpp"

namespace softjoint::sim {

// Settled angle at gauge pressures p0, p1 (Pa), approached from the side `start_torque_Nm` pushes towards:
// that torque is applied for 1 s and ramped to zero over 2 s (a monotonic approach), then 1 s to settle.
double settled_angle_rad(const PlantParams& p, double p0_Pa, double p1_Pa, double start_torque_Nm);

// Static torque balance of the joint with the Bouc-Wen state held at z (+1: approached from below, -1: from
// above), solved by bisection over the joint range: the edges of the hysteresis band.
double static_equilibrium_rad(const PlantParams& p, double p0_Pa, double p1_Pa, double z);

// Damped ringing frequency (Hz) after releasing torque_Nm, both bladders held at pressure_Pa; 0 if the
// response crosses its final value fewer than three times (over-damped).
double ringing_frequency_Hz(const PlantParams& p, double pressure_Pa, double torque_Nm);

// d tau / d theta from +/- torque_Nm held 4 s each, both bladders at pressure_Pa (N m/rad).
double static_stiffness_Nm_per_rad(const PlantParams& p, double pressure_Pa, double torque_Nm);

// Width (rad) at zero torque of the loop traced by a slow sinusoidal torque of amplitude torque_Nm and
// period period_s, both bladders at pressure_Pa: descending-branch angle minus ascending-branch angle.
double hysteresis_loop_width_rad(const PlantParams& p, double pressure_Pa, double torque_Nm, double period_s);

}  // namespace softjoint::sim
