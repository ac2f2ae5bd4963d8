#pragma once
// The fits of the identification, each on recorded data only (no plant parameters).

#include <functional>
#include <vector>

#include "rig.hpp"

namespace softjoint::sysid {

// Nelder-Mead simplex minimisation of f over R^n from x0 with initial step sizes; returns the best point.
std::vector<double> nelder_mead(const std::function<double(const std::vector<double>&)>& f,
                                std::vector<double> x0, const std::vector<double>& step, int max_evaluations);

// A recorded segment of one bladder's pressure loop: P_D (piecewise constant) and the measured P.
struct PressureSegment {
  std::vector<double> pd_kPa;
  std::vector<double> p_kPa;
  double dt_s;
};

struct PressureFit {
  double a_per_s;
  double b_per_s;
  double rms_kPa;
};

// Output-error fit of Pdot = -a P + b P_D (Eq. 4): the model is simulated from each segment's first
// measured pressure with the recorded P_D, and a, b minimise the RMS difference to the measured P.
PressureFit fit_pressure_model(const std::vector<PressureSegment>& segments);

// Simulates Eq. 4 (exact discretisation at dt) from p0 with the given P_D sequence.
std::vector<double> simulate_pressure(double a, double b, double p0, const std::vector<double>& pd, double dt_s);

struct SurfacePoint {
  double p0_kPa;
  double p1_kPa;
  double theta_rad;
};

struct PlaneFit {
  double alpha1_rad;
  double alpha2_rad_per_kPa;
  double alpha3_rad_per_kPa;
  double smooth_rms_rad;  // residual of the smoothing (quadratic) surface over the window
  double plane_rms_rad;   // residual of the tangent plane over the same points
  int points;
};

// Smooths the steady-state surface with a least-squares quadratic in (P_0, P_1) over the points within
// window_kPa of the operating point, then returns its tangent plane there (Eq. 5).
bool fit_tangent_plane(const std::vector<SurfacePoint>& points, double op0_kPa, double op1_kPa, double window_kPa,
                       PlaneFit* out);

// Least-squares line theta = c + torque / K through static (torque, angle) pairs: returns K, and the RMS.
bool fit_static_stiffness(const std::vector<double>& torque_Nm, const std::vector<double>& theta_rad,
                          double* stiffness_Nm_per_rad, double* rms_rad);

// A recorded angle step: measured pressures and desired pressures, the angle (gyro integrated from a
// static accelerometer anchor) and its rate.
struct AngleSegment {
  std::vector<double> pd0, pd1, p0, p1;  // kPa
  std::vector<double> theta_rad;
  double thetadot0_rad_per_s;
  double dt_s;
};

struct AngleFit {
  double ks_over_i;  // K_s / I, 1/s^2 (rad/kPa folded into alpha)
  double kd_over_i;  // K_d / I, 1/s
  double rms_rad;
};

// The two torque structures of core/model (ModelStructure), fitted separately: their K_s/I and K_d/I differ,
// because Eq. 7 drives the joint by P_D - P (so the pressure loop's lag is folded into the joint's dynamics)
// while the equilibrium plane pulls it towards the plane of the current pressures.
enum class AngleModel {
  kPaperEq7,          // thetaddot = (K_s/I)(alpha_2 (P_D0 - P_0) + alpha_3 (P_D1 - P_1)) - (K_d/I) thetadot
  kEquilibriumPlane,  // thetaddot = (K_s/I)(c + alpha_2 P_0 + alpha_3 P_1 - theta) - (K_d/I) thetadot
};

// Output-error fit of one structure, driven by the recorded pressures, from each segment's initial angle and
// rate. For the equilibrium plane each segment gets its own offset c, the one that makes the plane meet the
// segment's final angle (what the controller's disturbance estimate d does online), so that the plane's
// error at that operating point does not bias the dynamics.
AngleFit fit_angle_model(const std::vector<AngleSegment>& segments, double alpha2, double alpha3,
                         AngleModel model = AngleModel::kPaperEq7);

// Simulates a structure driven by recorded pressures (semi-implicit Euler at dt).
std::vector<double> simulate_angle(const AngleSegment& seg, double alpha2, double alpha3, double ks_over_i,
                                   double kd_over_i, AngleModel model = AngleModel::kPaperEq7);

}  // namespace softjoint::sysid
