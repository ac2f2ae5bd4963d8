// The numbers of issue 3 for ./softjoint bench mpc:
//   mpc_report json OUT.json   per-solve times and active-set steps over the closed-loop scenario (float and
//                              double, dt = 1/300 s and 1 ms), objective gaps on 500 random instances against
//                              the exact reference, closed-loop IAE against the exact reference (full 2 s steps)
//   mpc_report solves N        the first N solves of the scenario only (float, 1/300 s), for callgrind: the
//                              verb runs N = 0 and N = all and divides the difference in instructions by N.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "mpc_trace.hpp"
#include "random_problems.hpp"
#include "reference_qp.hpp"

namespace {

using softjoint::control::mpc::MpcSettings;
using softjoint::control::mpc::MpcSolver;
using softjoint::control::mpc::SolveStatus;

struct Timing {
  double median_us, p99_us, max_us;
  int iterations_median, iterations_max;
  double iae;
  int samples;
  int exhausted;  // solves of the replay that ran out of the work budget
  int work_max;   // the largest work charged by one solve
};

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const size_t i = static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

// Work: the solver's internal precision (float32 throughout is what the controller and the firmware run).
template <typename Scalar, typename Work = Scalar>
Timing time_scenario(double dt, const MpcSettings& settings = MpcSettings{}) {
  MpcSolver<Scalar, 20, Work> solver;
  (void)solver.configure(softjoint::mpc_test::scenario_model(dt), {}, {}, settings);
  Timing t{};
  const auto trace = softjoint::bench::record_trace<MpcSolver<Scalar, 20, Work>, Scalar>(&solver, dt, 2.0, &t.iae);
  std::vector<double> us(trace.size(), 1e300);
  std::vector<double> its(trace.size(), 0.0);
  // Three replays of the same warm-start sequence; each solve keeps its fastest time (the machine is shared).
  for (int pass = 0; pass < 3; ++pass) {
    solver.reset_warm_start();
    for (size_t i = 0; i < trace.size(); ++i) {
      const auto ref = softjoint::bench::scenario_reference<Scalar>(trace[i].goal_rad);
      const auto x = trace[i].x.template cast<Scalar>().eval();
      const auto u = trace[i].u_prev.template cast<Scalar>().eval();
      const auto start = std::chrono::steady_clock::now();
      const auto& sol = solver.solve(x, u, ref);
      const auto stop = std::chrono::steady_clock::now();
      us[i] = std::min(us[i], std::chrono::duration<double, std::micro>(stop - start).count());
      its[i] = sol.iterations;
      if (pass == 0) {
        t.exhausted += sol.budget_exhausted;
        t.work_max = std::max(t.work_max, sol.work);
      }
    }
  }
  t.median_us = percentile(us, 0.5);
  t.p99_us = percentile(us, 0.99);
  t.max_us = percentile(us, 1.0);
  t.iterations_median = static_cast<int>(percentile(its, 0.5));
  t.iterations_max = static_cast<int>(percentile(its, 1.0));
  t.samples = static_cast<int>(trace.size());
  return t;
}

double exact_iae(double dt) {
  const auto m = softjoint::mpc_test::scenario_model(dt);
  return softjoint::mpc_test::run_closed_loop(
      dt, 2.0, [&](const softjoint::model::StateVector<double>& x, const softjoint::model::InputVector<double>& u,
                   double goal) {
        softjoint::mpc_test::Problem p;
        p.model = m;
        p.x0 = x;
        p.previous_input = u;
        p.reference.assign(20, softjoint::mpc_test::pressure_targets(goal, softjoint::mpc_test::kStiffnessPressure_kPa));
        return softjoint::model::InputVector<double>(softjoint::mpc_test::solve_reference(p).inputs.col(0));
      });
}

// Objective gaps of cold solves on the random instances. to_convergence: no budget (the method's accuracy);
// otherwise the default settings, the work budget and the cap (what one period of the firmware returns from a
// cold start).
template <typename Work>
void gaps(std::vector<double>* out, int* capped, bool to_convergence = true) {
  std::mt19937 rng(1234u);
  for (int i = 0; i < 500; ++i) {
    const auto p = softjoint::mpc_test::random_problem(rng, 1.0 / 300.0, 20);
    const auto exact = softjoint::mpc_test::solve_reference(p);
    if (!exact.converged) continue;
    MpcSettings s;
    if (to_convergence) {
      s.max_iterations = 2000;
      s.work_budget = 0;
    }
    MpcSolver<float, 20, Work> solver;
    (void)solver.configure(p.model, p.weights, p.limits, s);
    softjoint::control::mpc::Reference<float, 20> r;
    for (size_t k = 0; k < r.size(); ++k) {
      r[k] = {static_cast<float>(p.reference[k].theta_goal_rad), static_cast<float>(p.reference[k].pressure_target0_kPa),
              static_cast<float>(p.reference[k].pressure_target1_kPa)};
    }
    const auto& sol = solver.solve(p.x0.cast<float>(), p.previous_input.cast<float>(), r);
    *capped += sol.status != SolveStatus::kSolved;
    out->push_back((softjoint::mpc_test::evaluate_cost(p, sol.inputs.template cast<double>()) - exact.objective) /
                   exact.objective);
  }
}

void print_timing(FILE* f, const char* name, const Timing& t, bool last) {
  std::fprintf(f,
               "    \"%s\": {\"median_us\": %.3f, \"p99_us\": %.3f, \"max_us\": %.3f, \"iterations_median\": %d, "
               "\"iterations_max\": %d, \"iae_rad_s\": %.6f, \"solves\": %d}%s\n",
               name, t.median_us, t.p99_us, t.max_us, t.iterations_median, t.iterations_max, t.iae, t.samples,
               last ? "" : ",");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "solves") == 0) {
    const int n = std::atoi(argv[2]);
    MpcSolver<float, 20, float> solver;
    (void)solver.configure(softjoint::mpc_test::scenario_model(1.0 / 300.0), {}, {}, MpcSettings{});
    int k = 0;
    double sink = 0.0;
    softjoint::mpc_test::run_closed_loop(
        1.0 / 300.0, 2.0,
        [&](const softjoint::model::StateVector<double>& x, const softjoint::model::InputVector<double>& u,
            double goal) {
          if (k++ >= n) return u;
          const auto& sol = solver.solve(x.cast<float>(), u.cast<float>(),
                                         softjoint::bench::scenario_reference<float>(goal));
          sink += static_cast<double>(sol.first_input(0));
          return softjoint::model::InputVector<double>(sol.first_input.cast<double>());
        });
    std::printf("%d solves, checksum %.3f\n", std::min(k, n), sink);
    return 0;
  }
  if (argc != 3 || std::strcmp(argv[1], "json") != 0) {
    std::fprintf(stderr, "usage: mpc_report json OUT.json | mpc_report solves N\n");
    return 2;
  }
  const Timing f300 = time_scenario<float>(1.0 / 300.0);
  MpcSettings unbounded;
  unbounded.work_budget = 0;
  const Timing f300u = time_scenario<float>(1.0 / 300.0, unbounded);
  const Timing f1k = time_scenario<float>(1e-3);
  const Timing fd300 = time_scenario<float, double>(1.0 / 300.0);
  const Timing d300 = time_scenario<double>(1.0 / 300.0);
  const Timing d1k = time_scenario<double>(1e-3);
  std::vector<double> g;
  int capped = 0;
  gaps<float>(&g, &capped);
  std::vector<double> gd;
  int capped_d = 0;
  gaps<double>(&gd, &capped_d);
  std::vector<double> gb;
  int capped_b = 0;
  gaps<float>(&gb, &capped_b, false);
  const double iae_exact = exact_iae(1.0 / 300.0);
  FILE* f = std::fopen(argv[2], "w");
  if (f == nullptr) return 1;
  std::fprintf(f, "{\n  \"scenario\": \"paper steps -60..60..-60 deg, 2 s each, discrete model as plant, T = 20\",\n");
  std::fprintf(f, "  \"solver\": \"MpcSolver<float, 20, float> (float32 throughout, as in JointController and the firmware)\",\n");
  std::fprintf(f, "  \"host_median_us\": %.3f,\n  \"host_p99_us\": %.3f,\n  \"host_max_us\": %.3f,\n", f300.median_us,
               f300.p99_us, f300.max_us);
  std::fprintf(f, "  \"iterations_median\": %d,\n  \"iterations_max\": %d,\n", f300.iterations_median,
               f300.iterations_max);
  std::fprintf(f, "  \"objective_gap_median\": %.3e,\n  \"objective_gap_max\": %.3e,\n", percentile(g, 0.5),
               percentile(g, 1.0));
  std::fprintf(f, "  \"objective_gap_p95\": %.3e,\n", percentile(g, 0.95));
  std::fprintf(f, "  \"objective_instances\": %zu,\n  \"objective_instances_not_solved\": %d,\n", g.size(), capped);
  std::fprintf(f, "  \"objective_gap_double_internals_median\": %.3e,\n  \"objective_gap_double_internals_max\": %.3e,\n"
                  "  \"objective_double_internals_not_solved\": %d,\n", percentile(gd, 0.5), percentile(gd, 1.0), capped_d);
  std::fprintf(f, "  \"objective_gap_cold_at_budget_median\": %.3e,\n  \"objective_gap_cold_at_budget_p95\": %.3e,\n"
                  "  \"objective_gap_cold_at_budget_max\": %.3e,\n  \"objective_cold_at_budget_ended_early\": %d,\n",
               percentile(gb, 0.5), percentile(gb, 0.95), percentile(gb, 1.0), capped_b);
  std::fprintf(f, "  \"iae_ratio_vs_exact\": %.6f,\n", f300.iae / iae_exact);
  std::fprintf(f, "  \"iae_ratio_vs_exact_unbounded\": %.6f,\n", f300u.iae / iae_exact);
  std::fprintf(f, "  \"budget_exhausted\": %d,\n  \"work_max\": %d,\n", f300.exhausted, f300.work_max);
  std::fprintf(f, "  \"configs\": {\n");
  print_timing(f, "float_300Hz", f300, false);
  print_timing(f, "float_300Hz_no_budget", f300u, false);
  print_timing(f, "float_1kHz", f1k, false);
  print_timing(f, "float_double_internals_300Hz", fd300, false);
  print_timing(f, "double_300Hz", d300, false);
  print_timing(f, "double_1kHz", d1k, true);
  std::fprintf(f, "  },\n");
  // The Cortex-M4F figures come from fw_mpc_icount in QEMU; ./softjoint bench mpc fills them in.
  std::fprintf(f, "  \"m4f_median_instructions\": null,\n  \"m4f_max_instructions\": null,\n"
                  "  \"m4f_tick_instructions\": null\n}\n");
  std::fclose(f);
  std::printf("wrote %s\n", argv[2]);
  return 0;
}
