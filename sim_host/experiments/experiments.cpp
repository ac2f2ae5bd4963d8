#include "experiments.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <optional>

#include "analysis.hpp"
#include "scenarios.hpp"
#include "rng.hpp"
#include "softjoint/joint/joint_state.hpp"
#include "step_metrics.hpp"
#include "stiffness_staircase.hpp"

namespace softjoint::experiments {
namespace {

using closed_loop::kDeg_rad;
using closed_loop::kPsi_kPa;
using closed_loop::RunLog;
using closed_loop::Scenario;
using joint::ControlMode;

constexpr uint8_t kMpc4 = static_cast<uint8_t>(ControlMode::kPositionStiffnessMpc);
constexpr uint8_t kMpc2 = static_cast<uint8_t>(ControlMode::kBaselineMpc);
constexpr double kRadToDeg = 1.0 / kDeg_rad;
constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::optional<double> deg(std::optional<double> rad) {
  if (!rad) return std::nullopt;
  return *rad * kRadToDeg;
}

// A set_mode the controller refused (the baseline may not be available): the variant is reported as skipped.
bool mode_refused(const RunLog& log) {
  for (const auto& r : log.refusals) {
    if (r.action == closed_loop::OperatorAction::kSetMode) return true;
  }
  return false;
}

// The estimate is judged from 0.5 s on: the filter starts from the first accelerometer sample, taken while
// the joint still accelerates away from its initial state (about 12 deg of apparent tilt on the nominal plant),
// and needs a few hundred samples to average that out.
constexpr double kEstimateFrom_s = 0.5;

// The figures every experiment reports about its run(s): the estimate against the true angle and the share of
// time a valve is at its rail. Several runs: the largest of each over the runs.
struct RunQuality {
  double estimate_error_max_rad = 0.0;
  double estimate_error_rms_rad = 0.0;
  double valve_saturated_pct = 0.0;
  void add(const RunLog& log, double from_s) {
    const EstimateError e = estimate_error(log, std::fmax(from_s, kEstimateFrom_s), 1e9);
    estimate_error_max_rad = std::fmax(estimate_error_max_rad, e.max_rad);
    estimate_error_rms_rad = std::fmax(estimate_error_rms_rad, e.rms_rad);
    valve_saturated_pct = std::fmax(valve_saturated_pct, valve_saturated_pct_of(log, from_s));
  }
  static double valve_saturated_pct_of(const RunLog& log, double from_s) {
    return experiments::valve_saturated_pct(log, from_s, 1e9).value_or(0.0);
  }
  void write(JsonObject* o) const {
    o->number("estimate_error_max_deg", estimate_error_max_rad * kRadToDeg)
        .number("estimate_error_rms_deg", estimate_error_rms_rad * kRadToDeg)
        .number("estimate_error_from_s", kEstimateFrom_s)
        .number("valve_saturated_pct", valve_saturated_pct);
  }
};

// Peak to peak above 5 Hz in the last 5 s of every hold (every constant-goal segment of the run from from_s on):
// the chatter figure of issue 10. Returns the per-hold values; holds shorter than 5 s use what they have.
std::vector<double> hold_oscillations_rad(const RunLog& log, double from_s) {
  std::vector<double> out;
  std::size_t begin = 0;
  while (begin < log.rows.size() && log.rows[begin].t_s < from_s) ++begin;
  while (begin < log.rows.size()) {
    std::size_t end = begin + 1;
    while (end < log.rows.size() &&
           std::fabs(log.rows[end].theta_goal_rad - log.rows[begin].theta_goal_rad) <= 1e-9) {
      ++end;
    }
    const double t_end = log.rows[end - 1].t_s;
    const auto pp = oscillation_pp_rad(log, std::fmax(log.rows[begin].t_s, t_end - 5.0), t_end);
    if (pp) out.push_back(*pp);
    begin = end;
  }
  return out;
}

double max_of(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::fmax(m, x);
  return m;
}

// The part of a run made of complete steps: from the first goal change after t_after_s up to (not including)
// the last goal change, so that neither a phantom step before the first change nor an empty step on the last
// sample is analysed.
Series complete_steps(const RunLog& log, double t_after_s) {
  double first = -1.0, last = -1.0;
  for (std::size_t i = 1; i < log.rows.size(); ++i) {
    if (log.rows[i].t_s <= t_after_s) continue;
    if (std::fabs(log.rows[i].theta_goal_rad - log.rows[i - 1].theta_goal_rad) > 1e-9) {
      if (first < 0.0) first = log.rows[i].t_s;
      last = log.rows[i].t_s;
    }
  }
  if (first < 0.0 || !(last > first)) return Series{};
  return series(log, first, last - 1e-7);
}

struct Table1Row {
  std::string name;
  bool available = false;
  metrics::RunSummary summary;
};

void print_table1(const std::vector<Table1Row>& rows) {
  // Each cell: mean +- SD over the steps where the metric was reached, and how many of the steps that was.
  auto cell = [](const metrics::Statistic& s) {
    char buf[64];
    const std::size_t n = s.count + s.not_reached;
    if (!s.mean) {
      std::snprintf(buf, sizeof buf, "   n/a (0/%zu)", n);
    } else {
      std::snprintf(buf, sizeof buf, "%7.3f +- %-6.3f (%zu/%zu)", *s.mean, s.stddev ? *s.stddev : 0.0, s.count, n);
    }
    return std::string(buf);
  };
  std::printf("\nTable I (30 deg steps between -60 and 60 deg, 10 s each; mean +- SD over the steps where the "
              "metric was reached, (reached/steps))\n");
  std::printf("%-22s %-26s %-26s %-26s\n", "controller", "90% rise [s]", "5% settling [s]", "overshoot [%]");
  std::printf("%-22s %-26s %-26s %-26s\n", "paper 4-state MPC", "  0.556", "  1.357", "  2.561");
  std::printf("%-22s %-26s %-26s %-26s\n", "paper 2-state MPC", "  1.319", "  2.985", " 24.408");
  for (const Table1Row& r : rows) {
    if (!r.available) {
      std::printf("%-22s (not available: the controller refused the mode)\n", r.name.c_str());
      continue;
    }
    std::printf("%-22s %-26s %-26s %-26s\n", ("ours " + r.name).c_str(), cell(r.summary.rise_time_s).c_str(),
                cell(r.summary.settling_time_s).c_str(), cell(r.summary.overshoot_pct).c_str());
  }
  std::printf("\n");
}

}  // namespace

// ---------------------------------------------------------------------------------------------- table1
bool run_table1(const RunContext& ctx, JsonObject* summary, std::string* error) {
  const closed_loop::StepSequence seq = closed_loop::table1_sequence();
  const double t0 = closed_loop::first_step_time_s(seq);
  struct Variant {
    const char* name;
    uint8_t mode;
    bool paper_model;
  };
  const Variant variants[] = {{"mpc4", kMpc4, false}, {"mpc2", kMpc2, false}, {"mpc4_paper_model", kMpc4, true}};
  std::vector<Table1Row> rows;
  for (const Variant& v : variants) {
    joint::ControllerConfig config = ctx.controller;
    if (v.paper_model) config.mpc_model = model::ModelStructure::kPaper;
    RunLog log;
    if (!run_scenario(ctx, config, closed_loop::step_sequence_scenario("table1", v.mode, seq), &log, error)) {
      return false;
    }
    Table1Row row;
    row.name = v.name;
    JsonObject o;
    if (mode_refused(log)) {
      o.boolean("available", false).text("reason", "set_mode refused by the controller");
      summary->object(v.name, o);
      rows.push_back(row);
      continue;
    }
    if (!write_csv(ctx, log, std::string("table1_") + v.name + ".csv", error)) return false;
    // From the sample before the first step: the -60 deg hold is the first segment, not a step.
    const Series s = series(log, t0 - 0.0015, 1e9);
    const metrics::RunAnalysis a = metrics::analyze_run(s.t_s, s.goal_rad, s.theta_rad);
    row.available = true;
    row.summary = metrics::summarize(a.steps);
    o.boolean("available", true);
    o.number("rise_s", row.summary.rise_time_s.mean).number("rise_s_sd", row.summary.rise_time_s.stddev);
    o.number("settling_s", row.summary.settling_time_s.mean)
        .number("settling_s_sd", row.summary.settling_time_s.stddev);
    o.number("overshoot_pct", row.summary.overshoot_pct.mean)
        .number("overshoot_pct_sd", row.summary.overshoot_pct.stddev);
    o.integer("steps", static_cast<long long>(row.summary.steps));
    o.integer("rise_not_reached", static_cast<long long>(row.summary.rise_time_s.not_reached));
    o.integer("settling_not_reached", static_cast<long long>(row.summary.settling_time_s.not_reached));
    o.integer("rise_reached", static_cast<long long>(row.summary.rise_time_s.count));
    o.integer("settling_reached", static_cast<long long>(row.summary.settling_time_s.count));
    o.text("mean_definition", "over all steps; a step whose metric was never reached counts as its whole window");
    o.integer("faults", faults_seen(log));
    RunQuality quality;
    quality.add(log, t0);
    quality.write(&o);
    const std::vector<double> osc = hold_oscillations_rad(log, t0);
    std::vector<double> osc_deg;
    for (double x : osc) osc_deg.push_back(x * kRadToDeg);
    o.number("hold_oscillation_deg_pp", max_of(osc) * kRadToDeg).numbers("hold_oscillation_deg_pp_per_hold", osc_deg);
    std::vector<double> rise, settle, over;
    for (const auto& st : a.steps) {
      rise.push_back(st.rise_time_s ? *st.rise_time_s : kNaN);
      settle.push_back(st.settling_time_s ? *st.settling_time_s : kNaN);
      over.push_back(st.overshoot_pct);
    }
    o.numbers("rise_s_per_step", rise).numbers("settling_s_per_step", settle).numbers("overshoot_pct_per_step", over);
    summary->object(v.name, o);
    rows.push_back(row);
  }
  JsonObject paper;
  paper.object("mpc4", JsonObject().number("rise_s", 0.556).number("settling_s", 1.357).number("overshoot_pct", 2.561));
  paper.object("mpc2", JsonObject().number("rise_s", 1.319).number("settling_s", 2.985).number("overshoot_pct", 24.408));
  summary->object("paper", paper);
  if (rows[0].available && rows[1].available) {
    const auto& a = rows[0].summary;
    const auto& b = rows[1].summary;
    auto better = [](const metrics::Statistic& x, const metrics::Statistic& y) {
      return x.mean && y.mean && *x.mean < *y.mean && x.not_reached <= y.not_reached;
    };
    summary->boolean("mpc4_beats_mpc2_on_all_three",
                     better(a.rise_time_s, b.rise_time_s) && better(a.settling_time_s, b.settling_time_s) &&
                         better(a.overshoot_pct, b.overshoot_pct));
  }
  print_table1(rows);
  return true;
}

// ---------------------------------------------------------------------------------------------- fig6
bool run_fig6(const RunContext& ctx, JsonObject* summary, std::string* error) {
  Scenario sc;
  closed_loop::builtin_scenario("fig6", kMpc4, &sc);
  RunLog log;
  if (!run_scenario(ctx, ctx.controller, sc, &log, error)) return false;
  if (!write_csv(ctx, log, "fig6.csv", error)) return false;
  // The first 5 s bring the joint from rest to the goal; the sine has run a full period by then.
  const double from_s = 5.0;
  const Series s = series(log, from_s, 1e9);
  const metrics::ErrorResult m = metrics::max_abs_error(s.t_s, s.goal_rad, s.theta_rad);
  const metrics::ErrorResult rms = metrics::rms_error(s.t_s, s.goal_rad, s.theta_rad);
  double ps_min = 1e9, ps_max = -1e9, p_sum_min = 1e9, p_sum_max = -1e9;
  for (const auto& r : log.rows) {
    if (r.t_s < from_s) continue;
    ps_min = std::fmin(ps_min, r.stiffness_pressure_kPa);
    ps_max = std::fmax(ps_max, r.stiffness_pressure_kPa);
    const double sum = r.pressure_kPa[0] + r.pressure_kPa[1];
    p_sum_min = std::fmin(p_sum_min, sum);
    p_sum_max = std::fmax(p_sum_max, sum);
  }
  summary->number("max_error_deg", m.value_rad * kRadToDeg).number("rms_error_deg", rms.value_rad * kRadToDeg);
  summary->number("theta_goal_deg", 0.0).number("from_s", from_s);
  summary->number("stiffness_pressure_min_kPa", ps_min).number("stiffness_pressure_max_kPa", ps_max);
  summary->number("pressure_sum_min_kPa", p_sum_min).number("pressure_sum_max_kPa", p_sum_max);
  summary->integer("faults", faults_seen(log));
  RunQuality quality;
  quality.add(log, from_s);
  quality.write(summary);
  const double t_end = log.rows.empty() ? 0.0 : log.rows.back().t_s;
  summary->number("hold_oscillation_deg_pp", oscillation_pp_rad(log, t_end - 5.0, t_end).value_or(kNaN) * kRadToDeg);
  summary->boolean("target_met", m.value_rad * kRadToDeg < 1.0);
  std::printf("fig6: max |error| %.3f deg (RMS %.3f deg) after %.0f s while P_S swings %.1f..%.1f kPa\n",
              m.value_rad * kRadToDeg, rms.value_rad * kRadToDeg, from_s, ps_min, ps_max);
  return true;
}

// ---------------------------------------------------------------------------------------------- fig7, fig8
namespace {
constexpr double kReachBand_rad = 1.0 * kDeg_rad;

bool run_square(const RunContext& ctx, const char* name, JsonObject* summary, std::string* error) {
  Scenario sc;
  closed_loop::builtin_scenario(name, kMpc4, &sc);
  RunLog log;
  if (!run_scenario(ctx, ctx.controller, sc, &log, error)) return false;
  if (!write_csv(ctx, log, std::string(name) + ".csv", error)) return false;
  // The first segment starts from rest at 0 deg (a 30 deg step, not 60): it is left out, and so is the step the
  // run ends on; the analysis runs from the first goal change to the last.
  const Series s = complete_steps(log, 0.2);
  const ReachResult r = error_after_reach(s, kReachBand_rad);
  std::vector<double> per_deg;
  for (double e : r.per_segment_max_error_rad) per_deg.push_back(e * kRadToDeg);
  summary->number("max_error_after_settle_deg", r.max_error_rad * kRadToDeg);
  summary->text("definition", "per step: max |theta - goal| from the first sample within 1 deg of the goal "
                              "to the next step");
  summary->integer("steps", static_cast<long long>(r.segments));
  summary->integer("steps_not_reached", static_cast<long long>(r.not_reached));
  summary->numbers("max_error_after_settle_deg_per_step", per_deg);
  const metrics::RunAnalysis a = metrics::analyze_run(s.t_s, s.goal_rad, s.theta_rad);
  const metrics::RunSummary m = metrics::summarize(a.steps);
  summary->number("rise_s", m.rise_time_s.mean).number("settling_s", m.settling_time_s.mean);
  summary->number("overshoot_pct", m.overshoot_pct.mean);
  summary->integer("rise_reached", static_cast<long long>(m.rise_time_s.count));
  summary->integer("settling_reached", static_cast<long long>(m.settling_time_s.count));
  summary->integer("faults", faults_seen(log));
  RunQuality quality;
  quality.add(log, 0.2);
  quality.write(summary);
  summary->boolean("target_met", r.not_reached == 0 && r.max_error_rad * kRadToDeg < 2.0);
  std::printf("%s: max |error| after reaching each step %.3f deg over %zu steps (%zu not reached)\n", name,
              r.max_error_rad * kRadToDeg, r.segments, r.not_reached);
  return true;
}
}  // namespace

bool run_fig7(const RunContext& ctx, JsonObject* summary, std::string* error) {
  return run_square(ctx, "fig7", summary, error);
}
bool run_fig8(const RunContext& ctx, JsonObject* summary, std::string* error) {
  return run_square(ctx, "fig8", summary, error);
}

// ---------------------------------------------------------------------------------------------- stiffness
bool run_stiffness(const RunContext& ctx, JsonObject* summary, std::string* error) {
  // The operator commands a stiffness in N m/rad (setpoint_stiffness, mapped to P_S by the controller's
  // identified K(P_S) curve) at 0 deg. Once the MPC has settled the joint there, the controller holds the
  // pressures it reached (hold_pressures mode): that is the stiffness a contact shorter than the offset-free
  // loop's disturbance time constant meets (a sustained torque is a disturbance the MPC rejects, see the
  // disturbance experiment). K is the local slope d tau / d theta on one branch of the hysteresis, measured with
  // the staircase tools/sysid identifies K(P_S) with (sim_host/plant/stiffness_staircase.hpp); the band between
  // the branches is reported on its own.
  // Six stiffnesses across what the P_S range reaches (K(0..137.9 kPa) = 9..62 N m/rad with the tuned curve).
  const std::vector<double> commanded = {15.0, 24.0, 33.0, 42.0, 51.0, 60.0};  // N m/rad
  const double settle_s = 3.0;
  const sim::StiffnessStaircase st;
  std::vector<double> measured, error_pct, band_deg, ps_used;
  RunQuality quality;
  double worst_pct = 0.0;
  bool all_measured = true;
  for (double k_cmd : commanded) {
    Scenario sc;
    sc.name = "stiffness";
    closed_loop::add_standard_start(&sc, kMpc4);
    closed_loop::add_operator_event(&sc, closed_loop::setpoint_stiffness_at(0.1, 0.0, k_cmd));
    const double hold_at_s = settle_s;
    closed_loop::add_operator_event(&sc, closed_loop::mode_at(hold_at_s,
                                                              static_cast<uint8_t>(ControlMode::kHoldPressures)));
    double t = hold_at_s + 0.2;
    auto level = [&](double torque_Nm) {
      closed_loop::add_plant_event(&sc, closed_loop::torque_at(t, torque_Nm));
      t += st.hold_s;
      return t;
    };
    level(st.preload_Nm);
    for (double x : st.switch_levels_Nm) level(x);
    std::vector<double> level_end_s;
    for (double x : st.measure_levels_Nm) level_end_s.push_back(level(x));
    level(st.overshoot_Nm);
    const double down_end_s = level(st.middle_level_Nm());
    sc.duration_s = t + 0.1;
    RunLog log;
    if (!run_scenario(ctx, ctx.controller, sc, &log, error)) return false;
    char file[64];
    std::snprintf(file, sizeof file, "stiffness_%02.0fNm_per_rad.csv", k_cmd);
    if (!write_csv(ctx, log, file, error)) return false;
    quality.add(log, 0.5);
    std::vector<double> theta;
    for (double end : level_end_s) theta.push_back(mean_theta(log, end - st.average_s, end).value_or(kNaN));
    // A refused stiffness command is a failure of this experiment, not a measurement at some other P_S.
    const double k = log.refusals.empty() ? sim::staircase_stiffness(st.measure_levels_Nm, theta).value_or(kNaN) : kNaN;
    const auto down = mean_theta(log, down_end_s - st.average_s, down_end_s);
    band_deg.push_back(down ? (*down - theta[st.measure_levels_Nm.size() / 2]) * kRadToDeg : kNaN);
    double ps = kNaN;
    for (const auto& r : log.rows) {
      if (r.t_s <= hold_at_s) ps = r.stiffness_pressure_kPa;
    }
    ps_used.push_back(ps);
    measured.push_back(k);
    const double pct = std::isfinite(k) ? 100.0 * (k - k_cmd) / k_cmd : kNaN;
    error_pct.push_back(pct);
    if (std::isfinite(pct)) {
      worst_pct = std::fmax(worst_pct, std::fabs(pct));
    } else {
      all_measured = false;
    }
    std::printf("stiffness: commanded %5.1f N m/rad (P_S %6.1f kPa) -> measured %6.2f N m/rad (%+.1f %%), band %.2f deg\n",
                k_cmd, ps, k, pct, band_deg.back());
  }
  summary->numbers("stiffness_commanded_Nm_per_rad", commanded).numbers("stiffness_measured_Nm_per_rad", measured);
  summary->numbers("stiffness_error_pct", error_pct).numbers("stiffness_pressure_kPa", ps_used);
  summary->numbers("hysteresis_band_deg", band_deg);
  // A stiffness that could not be measured is reported as such, never as a small error.
  summary->number("stiffness_error_max_pct", all_measured ? std::optional<double>(worst_pct) : std::nullopt);
  summary->integer("stiffness_measured_count", static_cast<long long>(
                                                    std::count_if(measured.begin(), measured.end(),
                                                                  [](double v) { return std::isfinite(v); })));
  double kmin = 1e300, kmax = 0.0;
  for (double k : measured) {
    if (std::isfinite(k)) kmin = std::fmin(kmin, k), kmax = std::fmax(kmax, k);
  }
  summary->number("stiffness_ratio", kmax > 0.0 && all_measured ? std::optional<double>(kmax / kmin) : std::nullopt);
  summary->text("stiffness_ratio_definition", "largest measured K over the smallest, over the commanded stiffnesses");
  summary->text("definition", "K = local slope d tau / d theta on the rising branch (sim_host/plant/"
                              "stiffness_staircase.hpp: preload -6 N m, switch levels -3, 0, measured 1..3 N m in "
                              "0.5 N m steps), pressures held at what the MPC reached for the commanded stiffness "
                              "at 0 deg; band = descending minus rising angle at 2 N m");
  quality.write(summary);
  summary->boolean("target_met", all_measured && worst_pct <= 10.0);
  return true;
}

// ---------------------------------------------------------------------------------------------- disturbance
bool run_disturbance(const RunContext& ctx, JsonObject* summary, std::string* error) {
  const double ps = 10.0 * kPsi_kPa;
  const double step_at_s = 4.0, step_off_s = 9.0, impulse_at_s = 13.0, end_s = 18.0;
  const double step_Nm = 3.0, impulse_Nm = 20.0, impulse_s = 0.02;
  Scenario sc;
  sc.name = "disturbance";
  sc.duration_s = end_s;
  closed_loop::add_standard_start(&sc, kMpc4);
  closed_loop::add_operator_event(&sc, closed_loop::setpoint_at(0.1, 0.0, ps));
  closed_loop::add_plant_event(&sc, closed_loop::torque_at(step_at_s, step_Nm));
  closed_loop::add_plant_event(&sc, closed_loop::torque_at(step_off_s, 0.0));
  sim::FaultEvent pulse;
  pulse.type = sim::FaultType::kExternalTorquePulse;
  pulse.start_s = impulse_at_s;
  pulse.duration_s = impulse_s;
  pulse.magnitude = impulse_Nm;
  closed_loop::add_plant_event(&sc, closed_loop::fault_at(impulse_at_s - 0.5, pulse));
  RunLog log;
  if (!run_scenario(ctx, ctx.controller, sc, &log, error)) return false;
  if (!write_csv(ctx, log, "disturbance.csv", error)) return false;
  // Deviations are measured from where the joint held before each disturbance (the mean over the second
  // before it), so that the controller's steady-state offset from the goal is not counted as deviation.
  const double band = 1.0 * kDeg_rad;
  const double before_step = mean_theta(log, step_at_s - 1.0, step_at_s).value_or(0.0);
  const double before_impulse = mean_theta(log, impulse_at_s - 1.0, impulse_at_s).value_or(0.0);
  const Deviation st = deviation_after(log, step_at_s, step_off_s, before_step, band);
  const auto held = mean_theta(log, step_off_s - 1.0, step_off_s);
  const std::optional<double> offset = held ? std::optional<double>(*held - before_step) : std::nullopt;
  const Deviation im = deviation_after(log, impulse_at_s, end_s, before_impulse, band);
  JsonObject s, i;
  s.number("torque_Nm", step_Nm).number("peak_deviation_deg", st.peak_rad * kRadToDeg);
  s.number("recovery_s", st.recovery_s).number("steady_offset_deg", deg(offset));
  i.number("torque_Nm", impulse_Nm).number("duration_s", impulse_s).number("impulse_Nms", impulse_Nm * impulse_s);
  i.number("peak_deviation_deg", im.peak_rad * kRadToDeg).number("recovery_s", im.recovery_s);
  summary->object("step", s).object("impulse", i);
  summary->text("recovery_definition", "time from the disturbance to the last sample more than 1 deg from the mean "
                                       "angle of the second before it");
  summary->number("angle_before_step_deg", before_step * kRadToDeg);
  summary->number("angle_before_impulse_deg", before_impulse * kRadToDeg);
  summary->integer("faults", faults_seen(log));
  RunQuality quality;
  quality.add(log, 0.5);
  quality.write(summary);
  // The estimate after the impulse: the last time it is more than 0.5 deg from the true angle, from the impulse.
  double last_off_s = impulse_at_s;
  for (const auto& r : log.rows) {
    if (r.t_s >= impulse_at_s && std::fabs(r.theta_estimate_rad - r.theta_rad) > 0.5 * kDeg_rad) last_off_s = r.t_s;
  }
  summary->number("impulse_estimate_recovery_s", last_off_s - impulse_at_s);
  summary->text("impulse_estimate_recovery_definition",
                "time from the impulse to the last sample whose estimate is more than 0.5 deg from the true angle");
  std::printf("disturbance: %.1f N m step -> peak %.2f deg, offset %.2f deg; %.2f N m s impulse -> peak %.2f deg, "
              "recovery %.3f s\n",
              step_Nm, st.peak_rad * kRadToDeg, offset ? *offset * kRadToDeg : kNaN, impulse_Nm * impulse_s,
              im.peak_rad * kRadToDeg, im.recovery_s ? *im.recovery_s : kNaN);
  return true;
}

// ---------------------------------------------------------------------------------------------- tracking
bool run_tracking(const RunContext& ctx, JsonObject* summary, std::string* error) {
  const double amplitude = 20.0 * kDeg_rad, ps = 10.0 * kPsi_kPa, settle_s = 3.0;
  const std::vector<double> freqs = {0.1, 0.2, 0.5, 1.0};
  std::vector<double> rms_deg, lag_deg, gain;
  RunQuality quality;
  for (double f : freqs) {
    // Whole periods after one period of transient: at least 2 measured periods.
    const double periods = f < 0.15 ? 2.0 : (f < 0.4 ? 3.0 : 5.0);
    const double t_from = 0.1 + settle_s + 1.0 / f;
    const double duration = t_from + periods / f;
    RunLog log;
    char name[32];
    std::snprintf(name, sizeof name, "tracking_%.1fHz", f);
    if (!run_scenario(ctx, ctx.controller,
                      closed_loop::sine_tracking_scenario(name, kMpc4, amplitude, f, ps, settle_s, duration), &log,
                      error)) {
      return false;
    }
    if (!write_csv(ctx, log, std::string(name) + ".csv", error)) return false;
    quality.add(log, t_from);
    const Series s = series(log, t_from, duration);
    const metrics::ErrorResult rms = metrics::rms_error(s.t_s, s.goal_rad, s.theta_rad);
    SineFit fg, ft;
    const bool ok = fit_sine(s.t_s, s.goal_rad, f, &fg) && fit_sine(s.t_s, s.theta_rad, f, &ft);
    double lag = ok ? fg.phase_rad - ft.phase_rad : kNaN;
    while (lag > kPi) lag -= 2.0 * kPi;
    while (lag < -kPi) lag += 2.0 * kPi;
    rms_deg.push_back(rms.value_rad * kRadToDeg);
    lag_deg.push_back(lag * kRadToDeg);
    gain.push_back(ok ? ft.amplitude / fg.amplitude : kNaN);
    std::printf("tracking %.1f Hz, +-20 deg: RMS error %.2f deg, phase lag %.1f deg, gain %.3f\n", f,
                rms.value_rad * kRadToDeg, lag * kRadToDeg, gain.back());
  }
  summary->numbers("frequency_Hz", freqs).numbers("rms_error_deg", rms_deg).numbers("phase_lag_deg", lag_deg);
  summary->numbers("amplitude_ratio", gain).number("amplitude_deg", 20.0);
  quality.write(summary);
  return true;
}

// ---------------------------------------------------------------------------------------------- montecarlo
bool run_montecarlo(const RunContext& ctx, JsonObject* summary, std::string* error) {
  // Each run: the plant's I, K_d, C, V, T_h (both terms) scaled by independent factors in [0.7, 1.3], the
  // sensors' bias spreads scaled by [1, 2] with the run's own seed (so each run draws new offsets and biases),
  // a transport latency of 5-20 ms between the sensors and the controller, and a 15 s fig7-like run: +-30 deg
  // steps at 0.2 Hz with P_S a 0.13 Hz sine. It passes when every step is reached, the error after reaching
  // stays under 2 deg, and no fault latched.
  const int runs = 20;
  sim::Rng rng(ctx.seed * 0x9E3779B97F4A7C15ull + 12345u);
  auto uniform = [&rng](double lo, double hi) { return lo + (hi - lo) * rng.uniform(); };
  int passed = 0;
  RunQuality quality;
  std::vector<double> errors, latencies;
  JsonObject runs_json;
  std::FILE* table = std::fopen((ctx.out_dir + "/montecarlo_runs.csv").c_str(), "w");
  if (table == nullptr) {
    *error = "cannot write montecarlo_runs.csv";
    return false;
  }
  std::fprintf(table, "run,seed,I_factor,Kd_factor,C_factor,V_factor,Th_factor,bias_factor,latency_ms,"
                      "max_error_after_reach_deg,not_reached,faults,pass\n");
  sim::PlantParams nominal;
  if (!sim::load_plant_params(ctx.plant_file, &nominal, error)) return false;
  for (int run = 0; run < runs; ++run) {
    const double fi = uniform(0.7, 1.3), fkd = uniform(0.7, 1.3), fc = uniform(0.7, 1.3), fv = uniform(0.7, 1.3);
    const double fth = uniform(0.7, 1.3), fb = uniform(1.0, 2.0);
    const int latency_ms = 5 + static_cast<int>(rng.next_u64() % 16u);
    Scenario sc;
    closed_loop::builtin_scenario("fig7", kMpc4, &sc);
    sc.duration_s = 15.1;
    while (!sc.operator_events.empty() && sc.operator_events.back().at_us > closed_loop::to_us(sc.duration_s)) {
      sc.operator_events.pop_back();
    }
    sc.name = "montecarlo";
    sc.seed = ctx.seed * 1000u + static_cast<uint64_t>(run);
    sc.sensor_delay_ticks = static_cast<uint32_t>(latency_ms);
    auto ov = [&sc](const char* key, double value) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "%s=%.17g", key, value);
      sc.plant_overrides.push_back(buf);
    };
    ov("inertia_kg_m2", nominal.inertia_kg_m2 * fi);
    ov("damping_Nm_s_per_rad", nominal.damping_Nm_s_per_rad * fkd);
    ov("valve_conductance_m3_per_s_Pa", nominal.valve_conductance_m3_per_s_Pa * fc);
    ov("bladder_volume_m3", nominal.bladder_volume_m3 * fv);
    ov("hysteresis_torque_Nm", nominal.hysteresis_torque_Nm * fth);
    ov("hysteresis_pressure_coeff_Nm_per_Pa", nominal.hysteresis_pressure_coeff_Nm_per_Pa * fth);
    ov("pressure_offset_sd_Pa", nominal.pressure_offset_sd_Pa * fb);
    ov("gyro_bias_sd_rad_per_s", nominal.gyro_bias_sd_rad_per_s * fb);
    ov("accel_bias_sd_m_per_s2", nominal.accel_bias_sd_m_per_s2 * fb);
    RunLog log;
    if (!run_scenario(ctx, ctx.controller, sc, &log, error, /*keep_seed=*/true)) return false;
    const Series s = complete_steps(log, 0.2);
    const ReachResult r = error_after_reach(s, kReachBand_rad);
    quality.add(log, 0.2);
    const int faults = faults_seen(log);
    const bool pass = r.not_reached == 0 && r.max_error_rad * kRadToDeg < 2.0 && faults == 0;
    // The first three runs' traces as examples, and every failing run's, so a failure can be looked at.
    if (run < 3 || !pass) {
      char file[48];
      std::snprintf(file, sizeof file, "montecarlo_run%02d.csv", run);
      if (!write_csv(ctx, log, file, error)) return false;
    }
    passed += pass ? 1 : 0;
    errors.push_back(r.max_error_rad * kRadToDeg);
    latencies.push_back(latency_ms);
    std::fprintf(table, "%d,%llu,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%d,%.4f,%zu,%d,%d\n", run,
                 static_cast<unsigned long long>(sc.seed), fi, fkd, fc, fv, fth, fb, latency_ms,
                 r.max_error_rad * kRadToDeg, r.not_reached, faults, pass ? 1 : 0);
    std::printf("  montecarlo run %2d/%d: latency %2d ms, max error after reach %.2f deg, %s\n", run + 1, runs,
                latency_ms, r.max_error_rad * kRadToDeg, pass ? "pass" : "FAIL");
    std::fflush(stdout);
  }
  std::fclose(table);
  summary->integer("runs", runs).integer("passed", passed).number("pass_rate", static_cast<double>(passed) / runs);
  summary->integer("seed", static_cast<long long>(ctx.seed));
  summary->numbers("max_error_after_settle_deg", errors).numbers("latency_ms", latencies);
  quality.write(summary);
  summary->text("criteria", "every +-30 deg step (0.2 Hz, P_S 0.13 Hz sine) reached within 1 deg, error after "
                            "reaching < 2 deg, no latched fault");
  summary->text("perturbations", "I, K_d, C, V_0, T_h0 and c_h x U[0.7, 1.3]; sensor bias spreads x U[1, 2]; "
                                 "sensor-to-controller latency U{5..20} ms");
  std::printf("montecarlo: %d of %d runs pass (seed %llu)\n", passed, runs, static_cast<unsigned long long>(ctx.seed));
  return true;
}

// ---------------------------------------------------------------------------------------------- registry
const std::vector<Experiment>& experiments() {
  static const std::vector<Experiment> list = {
      {"table1", "30 deg steps -60..60 deg: rise, settling, overshoot (Table I)", run_table1},
      {"fig6", "constant angle while P_S follows a 0.2 Hz sine (Fig. 6)", run_fig6},
      {"fig7", "+-30 deg steps at 0.2 Hz, P_S 0.13 Hz sine (Fig. 7)", run_fig7},
      {"fig8", "+-30 deg steps at 0.13 Hz, P_S 0.2 Hz sine (Fig. 8)", run_fig8},
      {"stiffness", "K = d tau / d theta against P_S, pressure loops only and full MPC", run_stiffness},
      {"disturbance", "torque step and impulse: peak deviation, recovery", run_disturbance},
      {"tracking", "0.1-1 Hz sines: RMS error, phase lag", run_tracking},
      {"montecarlo", "20 perturbed plants with latency: pass rate", run_montecarlo},
      {"faults", "every plant, bus and time fault alone: detected, ticks to the safe state", run_faults},
      {"soak", "--hours H of random operator traffic and plant faults with recoveries: every event explained",
       run_soak_experiment},
  };
  return list;
}

const Experiment* find_experiment(const std::string& name) {
  for (const Experiment& e : experiments()) {
    if (name == e.name) return &e;
  }
  return nullptr;
}

}  // namespace softjoint::experiments
