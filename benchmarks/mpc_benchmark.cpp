// Google Benchmark: one MPC solve per benchmark iteration, replaying the closed-loop scenario's sequence of
// states in order (so the warm starts are the real ones), at dt = 1/300 s and 1 ms, float32 throughout (the
// controller's), float with double internals, and double.
#include <benchmark/benchmark.h>

#include "mpc_trace.hpp"

namespace {

using softjoint::control::mpc::MpcSettings;
using softjoint::control::mpc::MpcSolver;

template <typename Scalar, typename Work = Scalar>
void BM_MpcClosedLoopSolve(benchmark::State& state) {
  const double dt = 1.0 / static_cast<double>(state.range(0));
  MpcSolver<Scalar, 20, Work> solver;
  if (solver.configure(softjoint::mpc_test::scenario_model(dt), {}, {}, MpcSettings{}) !=
      softjoint::control::mpc::ConfigStatus::kOk) {
    state.SkipWithError("configure failed");
    return;
  }
  double iae = 0.0;
  const auto trace = softjoint::bench::record_trace<MpcSolver<Scalar, 20, Work>, Scalar>(&solver, dt, 2.0, &iae);
  solver.reset_warm_start();
  size_t i = 0;
  double iterations = 0.0;
  for (auto _ : state) {
    const auto& s = trace[i];
    const auto& sol = solver.solve(s.x.template cast<Scalar>(), s.u_prev.template cast<Scalar>(),
                                   softjoint::bench::scenario_reference<Scalar>(s.goal_rad));
    benchmark::DoNotOptimize(sol.first_input.data());
    iterations += sol.iterations;
    if (++i == trace.size()) {
      i = 0;
      solver.reset_warm_start();
    }
  }
  state.counters["active_set_steps"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}

BENCHMARK_TEMPLATE(BM_MpcClosedLoopSolve, float)->Arg(300)->Arg(1000);
BENCHMARK_TEMPLATE(BM_MpcClosedLoopSolve, float, double)->Arg(300);
BENCHMARK_TEMPLATE(BM_MpcClosedLoopSolve, double)->Arg(300)->Arg(1000);

}  // namespace

BENCHMARK_MAIN();
