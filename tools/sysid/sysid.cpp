#include "sysid.hpp"

#include "stiffness_staircase.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <sstream>

#include "softjoint/joint/controller_config.hpp"

namespace softjoint::sysid {
namespace {

constexpr double kPsi_kPa = 6.894757;
constexpr double kRad_deg = 57.29577951308232;

double mean_over_tail(const std::vector<RigSample>& log, size_t begin, size_t end, double tail_s,
                      double RigSample::*field) {
  const size_t n = std::min<size_t>(end - begin, static_cast<size_t>(std::lround(tail_s / kRigPeriod_s)));
  double sum = 0.0;
  for (size_t k = end - n; k < end; ++k) sum += log[k].*field;
  return sum / static_cast<double>(n);
}

double mean_pressure_tail(const std::vector<RigSample>& log, size_t end, double tail_s, int i) {
  const size_t n = static_cast<size_t>(std::lround(tail_s / kRigPeriod_s));
  double sum = 0.0;
  for (size_t k = end - n; k < end; ++k) sum += log[k].p_kPa[i];
  return sum / static_cast<double>(n);
}

// Angle over [begin, end): the bias-corrected gyro integrated from a static accelerometer anchor.
AngleSegment angle_segment(const std::vector<RigSample>& log, size_t begin, size_t end, double anchor_rad,
                           double bias) {
  AngleSegment s;
  s.dt_s = kRigPeriod_s;
  double theta = anchor_rad;
  s.thetadot0_rad_per_s = log[begin].gyro_rad_per_s - bias;
  for (size_t k = begin; k < end; ++k) {
    s.pd0.push_back(log[k].pd_kPa[0]);
    s.pd1.push_back(log[k].pd_kPa[1]);
    s.p0.push_back(log[k].p_kPa[0]);
    s.p1.push_back(log[k].p_kPa[1]);
    s.theta_rad.push_back(theta);
    theta += (log[k].gyro_rad_per_s - bias) * kRigPeriod_s;
  }
  return s;
}

void replace_with_model_pressures(AngleSegment* seg, double a, double b) {
  seg->p0 = simulate_pressure(a, b, seg->p0.front(), seg->pd0, seg->dt_s);
  seg->p1 = simulate_pressure(a, b, seg->p1.front(), seg->pd1, seg->dt_s);
}

}  // namespace

SysidConfig short_config(const sim::PlantParams& plant, uint64_t seed) {
  SysidConfig c;
  c.plant = plant;
  c.seed = seed;
  // The pressure loop the controller ships (the parameter table's) without its derivative: the model's pressure
  // pole describes the PI loop, and the derivative, a phase lead for sensor latency, stays a correction on it
  // (sim_host/params/controller_tuned.ini has the comparison with a model identified with it).
  const control::PidParams<float> shipped = joint::ControllerConfig{}.pid;
  c.pid.kp_per_kPa = shipped.kp_per_kPa;
  c.pid.ki_per_kPa_s = shipped.ki_per_kPa_s;
  c.pid.kd_s_per_kPa = 0.0;
  c.pid.derivative_filter_s = shipped.derivative_filter_s;
  c.pid.output_min = shipped.output_min;
  c.pid.output_max = shipped.output_max;
  c.grid_min_kPa = c.op0_kPa - 5.0 * kPsi_kPa;
  c.grid_max_kPa = c.op0_kPa + 5.0 * kPsi_kPa;
  c.grid_step_kPa = 5.0 * kPsi_kPa;
  c.plane_window_kPa = 5.0 * kPsi_kPa;
  c.torque_levels_Nm = {-6.0, -3.0, 0.0, 3.0, 6.0};
  c.angle_steps_kPa = {20.684, -20.684, 34.474};
  c.stiffness_grid_kPa = {40.0, 70.0, 100.0};
  return c;
}

namespace {

struct StaircaseResult {
  double stiffness_Nm_per_rad = 0.0;  // mean of the two branches' local slopes
  double rms_rad = 0.0;
  double band_rad = 0.0;              // mean angle gap between the branches at the same torque
};

// A known torque staircase with the bladders held at (p0, p1): up to the top level and back down. The first
// level preloads the hysteresis onto one branch; each monotonic sweep is fitted alone (its local slope, the
// band excluded) and the two slopes averaged.
bool torque_staircase(const SysidConfig& c, double p0_kPa, double p1_kPa, Rig* rig, std::vector<RigSample>* log,
                      StaircaseResult* out) {
  rig->set_desired_kPa(p0_kPa, p1_kPa);
  rig->set_external_torque_Nm(c.torque_levels_Nm.front());
  rig->run(c.settle_s, log);
  std::vector<double> up_t, up_a, down_t, down_a;
  std::vector<double> sweep = c.torque_levels_Nm;
  for (auto it = c.torque_levels_Nm.rbegin() + 1; it != c.torque_levels_Nm.rend(); ++it) sweep.push_back(*it);
  for (size_t j = 0; j < sweep.size(); ++j) {
    rig->set_external_torque_Nm(sweep[j]);
    const size_t begin = log->size();
    rig->run(c.torque_hold_s, log);
    const double angle = mean_over_tail(*log, begin, log->size(), 0.5, &RigSample::accel_angle_rad);
    const bool ascending = j > 0 && j < c.torque_levels_Nm.size();
    const bool descending = j >= c.torque_levels_Nm.size();
    if (ascending) up_t.push_back(sweep[j]), up_a.push_back(angle);
    if (descending) down_t.push_back(sweep[j]), down_a.push_back(angle);
  }
  rig->set_external_torque_Nm(0.0);
  double k_up = 0.0, k_down = 0.0, rms_up = 0.0, rms_down = 0.0;
  if (!fit_static_stiffness(up_t, up_a, &k_up, &rms_up) || !fit_static_stiffness(down_t, down_a, &k_down, &rms_down)) {
    return false;
  }
  out->stiffness_Nm_per_rad = 0.5 * (k_up + k_down);
  out->rms_rad = std::sqrt(0.5 * (rms_up * rms_up + rms_down * rms_down));
  // The band: the descending sweep's angle against the ascending one's at the torques both visited.
  double gap = 0.0;
  int n = 0;
  for (size_t i = 0; i < down_t.size(); ++i) {
    for (size_t j = 0; j < up_t.size(); ++j) {
      if (down_t[i] == up_t[j]) gap += std::fabs(down_a[i] - up_a[j]), ++n;
    }
  }
  out->band_rad = n > 0 ? gap / static_cast<double>(n) : 0.0;
  return true;
}

// The local slope on one branch at (p_s, p_s), with the staircase the stiffness experiment checks against
// (sim_host/plant/stiffness_staircase.hpp).
bool branch_stiffness(double p_s_kPa, Rig* rig, std::vector<RigSample>* log, StaircaseResult* out) {
  const sim::StiffnessStaircase st;
  rig->set_desired_kPa(p_s_kPa, p_s_kPa);
  rig->set_external_torque_Nm(0.0);
  rig->run(2.0, log);
  auto level = [&](double torque_Nm) {
    rig->set_external_torque_Nm(torque_Nm);
    const size_t begin = log->size();
    rig->run(st.hold_s, log);
    return mean_over_tail(*log, begin, log->size(), st.average_s, &RigSample::accel_angle_rad);
  };
  level(st.preload_Nm);
  for (double t : st.switch_levels_Nm) level(t);
  std::vector<double> theta;
  for (double t : st.measure_levels_Nm) theta.push_back(level(t));
  level(st.overshoot_Nm);
  const double down = level(st.middle_level_Nm());
  rig->set_external_torque_Nm(0.0);
  const auto k = sim::staircase_stiffness(st.measure_levels_Nm, theta);
  if (!k) return false;
  out->stiffness_Nm_per_rad = *k;
  out->band_rad = down - theta[st.measure_levels_Nm.size() / 2];
  return true;
}

// Least-squares parabola y = k0 + k1 x + k2 x^2; false with fewer than 3 points or a singular fit.
bool fit_quadratic(const std::vector<double>& x, const std::vector<double>& y, double k[3], double* rms) {
  const size_t n = x.size();
  if (n < 3 || y.size() != n) return false;
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d aty = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d row(1.0, x[i], x[i] * x[i]);
    ata += row * row.transpose();
    aty += row * y[i];
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(ata);
  if (!lu.isInvertible()) return false;
  const Eigen::Vector3d c = lu.solve(aty);
  double sum = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double e = y[i] - (c(0) + c(1) * x[i] + c(2) * x[i] * x[i]);
    sum += e * e;
  }
  for (int j = 0; j < 3; ++j) k[j] = c(j);
  *rms = std::sqrt(sum / static_cast<double>(n));
  return true;
}

}  // namespace

bool run_sysid(const SysidConfig& c, SysidResult* r) {
  std::string error;
  if (!sim::validate_plant_params(c.plant, &error)) {
    r->error = "plant parameters: " + error;
    return false;
  }
  if (control::validate(c.pid) != control::PidParamsStatus::kOk) {
    r->error = "pressure PID: invalid gains or output limits (see control::validate)";
    return false;
  }
  Rig rig(c.plant, c.seed, c.pid);
  std::vector<RigSample> log;
  log.reserve(400000);

  // 0. Settle at the operating point; calibrate the gyro bias at rest.
  rig.set_desired_kPa(c.op0_kPa, c.op1_kPa);
  rig.run(3.0, &log);
  r->gyro_bias_rad_per_s = mean_over_tail(log, 0, log.size(), 1.0, &RigSample::gyro_rad_per_s);
  const double bias = r->gyro_bias_rad_per_s;

  // 1. Pressure steps on each bladder in turn, the other held at the operating point.
  std::vector<PressureSegment> all, fill, vent;
  for (int i = 0; i < 2; ++i) {
    const double op = i == 0 ? c.op0_kPa : c.op1_kPa;
    for (double target : {op + c.pressure_step_kPa, op, op - c.pressure_step_kPa, op}) {
      const double before = log.back().pd_kPa[i];
      const size_t begin = log.size();
      rig.set_desired_kPa(i == 0 ? target : c.op0_kPa, i == 1 ? target : c.op1_kPa);
      rig.run(c.pressure_hold_s, &log);
      PressureSegment seg{{}, {}, kRigPeriod_s};
      for (size_t k = begin; k < log.size(); ++k) {
        seg.pd_kPa.push_back(log[k].pd_kPa[i]);
        seg.p_kPa.push_back(log[k].p_kPa[i]);
      }
      all.push_back(seg);
      (target > before ? fill : vent).push_back(seg);
    }
  }
  const PressureFit pf = fit_pressure_model(all);
  r->pressure_pole_per_s = pf.a_per_s;
  r->pressure_gain_per_s = pf.b_per_s;
  r->pressure_rms_kPa = pf.rms_kPa;
  r->fill_only = fit_pressure_model(fill);
  r->vent_only = fit_pressure_model(vent);

  // 2. Steady-state surface: every point drained, then filled to its pressures and left to settle.
  for (double p0 = c.grid_min_kPa; p0 <= c.grid_max_kPa + 1e-6; p0 += c.grid_step_kPa) {
    for (double p1 = c.grid_min_kPa; p1 <= c.grid_max_kPa + 1e-6; p1 += c.grid_step_kPa) {
      rig.drain(c.drain_s, nullptr);
      rig.set_desired_kPa(p0, p1);
      const size_t begin = log.size();
      rig.run(c.settle_s, &log);
      const double tail = 0.5;
      r->surface.push_back(SurfacePoint{mean_pressure_tail(log, log.size(), tail, 0),
                                        mean_pressure_tail(log, log.size(), tail, 1),
                                        mean_over_tail(log, begin, log.size(), tail, &RigSample::accel_angle_rad)});
    }
  }
  if (!fit_tangent_plane(r->surface, c.op0_kPa, c.op1_kPa, 1.15 * c.plane_window_kPa, &r->plane)) {
    r->error = "steady-state surface: fewer than 6 points in the window, or degenerate";
    return false;
  }
  r->alpha1_rad = r->plane.alpha1_rad;
  r->alpha2_rad_per_kPa = r->plane.alpha2_rad_per_kPa;
  r->alpha3_rad_per_kPa = r->plane.alpha3_rad_per_kPa;

  // 3. Angle steps around the operating point (drained and refilled first, like every surface point).
  rig.drain(c.drain_s, nullptr);
  rig.set_desired_kPa(c.op0_kPa, c.op1_kPa);
  rig.run(3.0, &log);
  std::vector<AngleSegment> steps;
  AngleSegment held_out;
  std::vector<double> targets;
  for (double d : c.angle_steps_kPa) {
    targets.push_back(d);
    targets.push_back(0.0);
  }
  targets.push_back(c.held_out_step_kPa);
  for (size_t j = 0; j < targets.size(); ++j) {
    const double anchor = mean_over_tail(log, 0, log.size(), 0.3, &RigSample::accel_angle_rad);
    const size_t begin = log.size();
    rig.set_desired_kPa(c.op0_kPa + targets[j], c.op1_kPa - targets[j]);
    rig.run(c.angle_hold_s, &log);
    AngleSegment seg = angle_segment(log, begin, log.size(), anchor, bias);
    if (j + 1 == targets.size()) {
      held_out = seg;
    } else {
      steps.push_back(seg);
    }
  }
  // Eq. 7 is fitted with the pressures of the identified Eq. 4 model driven by P_D, not the measured ones:
  // the measured pressures also carry the bladders' compression by the joint's own motion, which Eq. 7
  // does not model and which makes the measured-pressure fit inconsistent between steps. This is also
  // exactly how the MPC will use the model (pressures as predicted states).
  for (AngleSegment& seg : steps) replace_with_model_pressures(&seg, r->pressure_pole_per_s, r->pressure_gain_per_s);
  r->angle = fit_angle_model(steps, r->alpha2_rad_per_kPa, r->alpha3_rad_per_kPa, AngleModel::kPaperEq7);
  r->angle_plane =
      fit_angle_model(steps, r->alpha2_rad_per_kPa, r->alpha3_rad_per_kPa, AngleModel::kEquilibriumPlane);
  r->angle_steps = steps;
  r->angle_steps.push_back(held_out);

  // 4. Static stiffness from a known torque staircase at the operating point.
  StaircaseResult stair;
  if (!torque_staircase(c, c.op0_kPa, c.op1_kPa, &rig, &log, &stair)) {
    r->error = "static stiffness: the angle did not follow the torque";
    return false;
  }
  r->stiffness_Nm_per_rad = stair.stiffness_Nm_per_rad;
  r->stiffness_rms_rad = stair.rms_rad;
  // 5. The stiffness curve K(P_S): the local slope on one branch with both bladders at each P_S.
  for (double ps : c.stiffness_grid_kPa) {
    StaircaseResult at;
    if (!branch_stiffness(ps, &rig, &log, &at)) {
      r->error = "stiffness curve: the angle did not follow the torque";
      return false;
    }
    r->stiffness_curve_kPa.push_back(ps);
    r->stiffness_curve_Nm_per_rad.push_back(at.stiffness_Nm_per_rad);
    r->hysteresis_band_rad.push_back(at.band_rad);
  }
  double curve[3] = {0.0, 0.0, 0.0};
  if (!fit_quadratic(r->stiffness_curve_kPa, r->stiffness_curve_Nm_per_rad, curve, &r->stiffness_curve_rms_Nm_per_rad)) {
    r->error = "stiffness curve: the fit is singular (fewer than 3 distinct P_S)";
    return false;
  }
  r->stiffness_curve_k0_Nm_per_rad = curve[0];
  r->stiffness_curve_k1_Nm_per_rad_per_kPa = curve[1];
  r->stiffness_curve_k2_Nm_per_rad_per_kPa2 = curve[2];
  const double lo = c.stiffness_grid_kPa.front(), hi = c.stiffness_grid_kPa.back();
  if (!(curve[1] + 2.0 * curve[2] * lo > 0.0) || !(curve[1] + 2.0 * curve[2] * hi > 0.0)) {
    r->error = "stiffness curve: K does not rise with P_S over the grid";
    return false;
  }
  rig.set_desired_kPa(c.op0_kPa, c.op1_kPa);

  // I and K_d of the structure the controller predicts with (ControllerConfig::mpc_model, the equilibrium plane):
  // Eq. 7's pair describes a different equation and is about 2x slower in natural frequency on this plant.
  r->inertia_kg_m2 = r->stiffness_Nm_per_rad / r->angle_plane.ks_over_i;
  r->damping_Nm_s_per_rad = r->inertia_kg_m2 * r->angle_plane.kd_over_i;

  // 5. Held-out step, predicted by the identified 4-state model from the desired pressures alone.
  AngleSegment predicted = held_out;
  replace_with_model_pressures(&predicted, r->pressure_pole_per_s, r->pressure_gain_per_s);
  const std::vector<double> model = simulate_angle(predicted, r->alpha2_rad_per_kPa, r->alpha3_rad_per_kPa,
                                                   r->angle_plane.ks_over_i, r->angle_plane.kd_over_i,
                                                   AngleModel::kEquilibriumPlane);
  double sum = 0.0;
  for (size_t k = 0; k < model.size(); ++k) sum += (model[k] - held_out.theta_rad[k]) * (model[k] - held_out.theta_rad[k]);
  r->held_out.rms_error_rad = std::sqrt(sum / static_cast<double>(model.size()));
  r->held_out.step_rad = held_out.theta_rad.back() - held_out.theta_rad.front();
  r->held_out.final_error_rad = model.back() - held_out.theta_rad.back();
  return true;
}

std::string format_report(const SysidConfig& c, const SysidResult& r) {
  std::ostringstream o;
  char line[512];
  auto add = [&](const char* fmt, auto... args) {
    std::snprintf(line, sizeof line, fmt, args...);
    o << line << "\n";
  };
  add("# pressure loop (Eq. 4), all steps: a = %.4f 1/s, b = %.4f 1/s, residual RMS %.3f kPa",
      r.pressure_pole_per_s, r.pressure_gain_per_s, r.pressure_rms_kPa);
  add("#   fill steps only: a = %.3f, b = %.3f (RMS %.3f kPa); vent steps only: a = %.3f, b = %.3f (RMS %.3f kPa)",
      r.fill_only.a_per_s, r.fill_only.b_per_s, r.fill_only.rms_kPa, r.vent_only.a_per_s, r.vent_only.b_per_s,
      r.vent_only.rms_kPa);
  add("# steady-state surface: %zu points, %d in the +/-%.1f kPa window around (%.2f, %.2f) kPa", r.surface.size(),
      r.plane.points, c.plane_window_kPa, c.op0_kPa, c.op1_kPa);
  add("#   quadratic smoothing RMS %.3f deg, tangent plane RMS %.3f deg", r.plane.smooth_rms_rad * kRad_deg,
      r.plane.plane_rms_rad * kRad_deg);
  add("#   alpha1 = %.5f rad (%.2f deg), alpha2 = %.6f rad/kPa, alpha3 = %.6f rad/kPa", r.alpha1_rad,
      r.alpha1_rad * kRad_deg, r.alpha2_rad_per_kPa, r.alpha3_rad_per_kPa);
  add("# static stiffness at the operating point: K_s = %.3f N m/rad (line fit RMS %.3f deg)", r.stiffness_Nm_per_rad,
      r.stiffness_rms_rad * kRad_deg);
  add("# stiffness curve K(P_S) = %.3f + %.5f P_S + %.3e P_S^2 N m/rad (both bladders at P_S; local slope on the "
      "rising branch, sim_host/plant/stiffness_staircase.hpp; fit RMS %.3f N m/rad):", r.stiffness_curve_k0_Nm_per_rad, r.stiffness_curve_k1_Nm_per_rad_per_kPa,
      r.stiffness_curve_k2_Nm_per_rad_per_kPa2, r.stiffness_curve_rms_Nm_per_rad);
  for (size_t i = 0; i < r.stiffness_curve_kPa.size(); ++i) {
    add("#   P_S %6.1f kPa: K %7.3f N m/rad, hysteresis band %.2f deg", r.stiffness_curve_kPa[i],
        r.stiffness_curve_Nm_per_rad[i], r.hysteresis_band_rad[i] * kRad_deg);
  }
  add("# angle steps, equilibrium plane (the controller's structure): K_s/I = %.2f 1/s^2, K_d/I = %.3f 1/s, "
      "residual RMS %.3f deg", r.angle_plane.ks_over_i, r.angle_plane.kd_over_i, r.angle_plane.rms_rad * kRad_deg);
  add("#   -> I = %.5f kg m^2, K_d = %.4f N m s/rad", r.inertia_kg_m2, r.damping_Nm_s_per_rad);
  add("# angle steps, Eq. 7 (the paper's structure, for comparison): K_s/I = %.2f 1/s^2, K_d/I = %.3f 1/s, "
      "residual RMS %.3f deg", r.angle.ks_over_i, r.angle.kd_over_i, r.angle.rms_rad * kRad_deg);
  add("# held-out step (%.2f deg): equilibrium-plane model from P_D alone (its own final-angle offset), RMS error "
      "%.3f deg (%.1f %% of the step), final error %.3f deg",
      r.held_out.step_rad * kRad_deg, r.held_out.rms_error_rad * kRad_deg,
      100.0 * r.held_out.rms_error_rad / std::fabs(r.held_out.step_rad), r.held_out.final_error_rad * kRad_deg);
  add("# gyro bias calibrated at rest: %.5f rad/s", r.gyro_bias_rad_per_s);
  add("# pressure PID used for the steps (the controller runs the same kp and ki): kp = %g 1/kPa, ki = %g 1/(kPa s), "
      "kd = %g s/kPa",
      c.pid.kp_per_kPa, c.pid.ki_per_kPa_s, c.pid.kd_s_per_kPa);
  add("# simulator seed %llu", static_cast<unsigned long long>(c.seed));
  return o.str();
}

bool write_controller_params(const std::string& path, const SysidConfig& c, const SysidResult& r, std::string* error) {
  std::ofstream out(path);
  if (!out) {
    *error = "cannot write '" + path + "'";
    return false;
  }
  char line[256];
  auto kv = [&](const char* key, double value, const char* unit) {
    std::snprintf(line, sizeof line, "%-24s = %.9g  # %s", key, value, unit);
    out << line << "\n";
  };
  out << "# Controller model (JointParams, core/include/softjoint/model/joint_model.hpp), identified from the\n"
         "# simulator by tools/sysid with the paper's procedure. Internal units: rad, kPa gauge, N m, s.\n"
         "# Generated file: rerun `sysid` rather than editing it.\n";
  kv("inertia_kg_m2", r.inertia_kg_m2, "kg m^2 (I)");
  kv("damping_Nm_s_per_rad", r.damping_Nm_s_per_rad, "N m s/rad (K_d)");
  kv("stiffness_Nm_per_rad", r.stiffness_Nm_per_rad, "N m/rad (K_s)");
  kv("alpha1_rad", r.alpha1_rad, "rad");
  kv("alpha2_rad_per_kPa", r.alpha2_rad_per_kPa, "rad/kPa");
  kv("alpha3_rad_per_kPa", r.alpha3_rad_per_kPa, "rad/kPa");
  kv("pressure_pole_per_s", r.pressure_pole_per_s, "1/s (a)");
  kv("pressure_gain_per_s", r.pressure_gain_per_s, "1/s (b)");
  kv("stiffness_curve.k0_Nm_per_rad", r.stiffness_curve_k0_Nm_per_rad, "N m/rad (K(P_S) = K_0 + K_1 P_S + K_2 P_S^2)");
  kv("stiffness_curve.k1_Nm_per_rad_per_kPa", r.stiffness_curve_k1_Nm_per_rad_per_kPa, "N m/rad/kPa");
  kv("stiffness_curve.k2_Nm_per_rad_per_kPa2", r.stiffness_curve_k2_Nm_per_rad_per_kPa2, "N m/rad/kPa^2");
  out << "#\n# Fit residuals and conditions\n" << format_report(c, r);
  if (!out) {
    *error = "write to '" + path + "' failed";
    return false;
  }
  return true;
}

}  // namespace softjoint::sysid
