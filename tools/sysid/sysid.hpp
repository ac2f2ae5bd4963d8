#pragma once
// The paper's identification procedure run on the simulator (Sec. IV-A):
//   1. pressure steps under the 1 kHz PID loops           -> a, b of Pdot = -a P + b P_D       (Eq. 4)
//   2. the steady-state surface theta(P_0, P_1), each point drained then filled, smoothed by a local
//      quadratic, tangent plane at the operating point    -> alpha_1, alpha_2, alpha_3          (Eq. 5)
//   3. antagonistic angle steps                           -> K_s/I and K_d/I of Eq. 7
//   4. a known external torque staircase (the lab's weights) at the operating point -> K_s, which fixes
//      the scale (a step response alone only gives the ratios K_s/I and K_d/I), so I and K_d follow.
//   5. the same staircase with both bladders at each P_S of a grid -> the stiffness curve K(P_S), a parabola
//      K = K_0 + K_1 P_S + K_2 P_S^2 (the pneumatic spring is linear in pressure, paper Eq. 15; the cubic spring
//      and the hysteresis bend it), which the controller
//      inverts to command a stiffness in N m/rad. K is the local slope d tau / d theta on one branch of the
//      hysteresis (sim_host/plant/stiffness_staircase.hpp, the staircase the stiffness experiment uses too);
//      the band between the branches is reported on its own.
// Only sensor data (pressure sensors, IMU) and the lab's own inputs are used; never the plant's parameters.

#include <string>
#include <vector>

#include "fit.hpp"
#include "plant_params.hpp"
#include "softjoint/control/pid.hpp"

namespace softjoint::sysid {

struct SysidConfig {
  sim::PlantParams plant;
  uint64_t seed = 1;
  control::PidParams<double> pid{};           // the pressure loop the controller will run (see sysid_main)
  double op0_kPa = 68.948;                    // operating point (10/10 psig)
  double op1_kPa = 68.948;
  double pressure_step_kPa = 34.474;          // 5 psig steps
  double pressure_hold_s = 1.5;
  std::vector<double> angle_steps_kPa = {20.684, -20.684, 34.474, -34.474};  // antagonistic +/- delta
  double held_out_step_kPa = 27.579;          // 4 psig, not used by the fit
  double angle_hold_s = 2.5;
  std::vector<double> torque_levels_Nm = {-6.0, -4.0, -2.0, 0.0, 2.0, 4.0, 6.0};
  double torque_hold_s = 2.0;
  std::vector<double> stiffness_grid_kPa = {20.0, 45.0, 70.0, 95.0, 120.0};  // P_S of the stiffness curve
  double grid_min_kPa = 0.0;                  // steady-state surface grid
  double grid_max_kPa = 137.9;
  double grid_step_kPa = 17.237;              // 2.5 psig
  double plane_window_kPa = 34.474;           // the quadratic smoothing uses points within +/- 5 psig
  double drain_s = 0.5;
  double settle_s = 2.0;
};

// A smaller run for tests: the surface only on a 3 x 3 grid around the operating point.
SysidConfig short_config(const sim::PlantParams& plant, uint64_t seed);

struct HeldOutCheck {
  double step_rad;        // measured angle change of the held-out step
  double rms_error_rad;   // identified 4-state model (from P_D alone) against the measurement
  double final_error_rad;
};

struct SysidResult {
  // JointParams (core/include/softjoint/model/joint_model.hpp)
  double inertia_kg_m2 = 0.0;
  double damping_Nm_s_per_rad = 0.0;
  double stiffness_Nm_per_rad = 0.0;
  double alpha1_rad = 0.0;
  double alpha2_rad_per_kPa = 0.0;
  double alpha3_rad_per_kPa = 0.0;
  double pressure_pole_per_s = 0.0;
  double pressure_gain_per_s = 0.0;
  // Fit quality
  double pressure_rms_kPa = 0.0;
  PressureFit fill_only{}, vent_only{};       // the asymmetry the paper's single (a, b) ignores
  PlaneFit plane{};
  double stiffness_rms_rad = 0.0;
  // Stiffness curve (step 5): K(P_S) = K_0 + K_1 P_S + K_2 P_S^2, its points, and the hysteresis band.
  double stiffness_curve_k0_Nm_per_rad = 0.0;
  double stiffness_curve_k1_Nm_per_rad_per_kPa = 0.0;
  double stiffness_curve_k2_Nm_per_rad_per_kPa2 = 0.0;
  double stiffness_curve_rms_Nm_per_rad = 0.0;
  std::vector<double> stiffness_curve_kPa, stiffness_curve_Nm_per_rad, hysteresis_band_rad;
  AngleFit angle{};        // Eq. 7 (the paper's structure), reported for comparison
  AngleFit angle_plane{};  // the equilibrium plane, the structure the controller predicts with: gives I, K_d
  HeldOutCheck held_out{};
  double gyro_bias_rad_per_s = 0.0;           // calibrated at rest
  std::vector<SurfacePoint> surface;          // the measured steady-state surface
  std::vector<AngleSegment> angle_steps;      // the fitted angle steps, then the held-out one last
  std::string error;                          // non-empty if a step failed
};

bool run_sysid(const SysidConfig& config, SysidResult* result);

// The controller's parameter file: JointParams keys with units, then the residuals and conditions as comments.
bool write_controller_params(const std::string& path, const SysidConfig& config, const SysidResult& result,
                             std::string* error);
// Human-readable report of the same.
std::string format_report(const SysidConfig& config, const SysidResult& result);

}  // namespace softjoint::sysid
