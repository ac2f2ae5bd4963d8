#include "table1_summary.hpp"

#include <limits>
#include <vector>

#include "runner.hpp"
#include "scenarios.hpp"
#include "step_metrics.hpp"

namespace softjoint::nodes {

experiments::JsonObject table1_variant_summary(const closed_loop::RunLog& log, double first_step_s) {
  experiments::JsonObject o;
  for (const auto& r : log.refusals) {
    if (r.action == closed_loop::OperatorAction::kSetMode) {
      o.boolean("available", false).text("reason", "set_mode refused by the controller");
      return o;
    }
  }
  const double t0 = first_step_s;
  const experiments::Series s = experiments::series(log, t0 - 0.0015, 1e9);
  const metrics::RunAnalysis a = metrics::analyze_run(s.t_s, s.goal_rad, s.theta_rad);
  const metrics::RunSummary sum = metrics::summarize(a.steps);
  o.boolean("available", true);
  o.number("rise_s", sum.rise_time_s.mean).number("rise_s_sd", sum.rise_time_s.stddev);
  o.number("settling_s", sum.settling_time_s.mean).number("settling_s_sd", sum.settling_time_s.stddev);
  o.number("overshoot_pct", sum.overshoot_pct.mean).number("overshoot_pct_sd", sum.overshoot_pct.stddev);
  o.integer("steps", static_cast<long long>(sum.steps));
  o.integer("rise_not_reached", static_cast<long long>(sum.rise_time_s.not_reached));
  o.integer("settling_not_reached", static_cast<long long>(sum.settling_time_s.not_reached));
  o.integer("faults", experiments::faults_seen(log));
  std::vector<double> rise, settle, over;
  for (const auto& st : a.steps) {
    rise.push_back(st.rise_time_s ? *st.rise_time_s : std::numeric_limits<double>::quiet_NaN());
    settle.push_back(st.settling_time_s ? *st.settling_time_s : std::numeric_limits<double>::quiet_NaN());
    over.push_back(st.overshoot_pct);
  }
  o.numbers("rise_s_per_step", rise).numbers("settling_s_per_step", settle).numbers("overshoot_pct_per_step", over);
  return o;
}

}  // namespace softjoint::nodes
