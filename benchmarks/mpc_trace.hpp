#pragma once
// The closed-loop scenario of issue 3 (tests/unit/mpc/mpc_scenario.hpp) run once with the solver under test,
// recording what each solve was given, so that benchmarks can replay exactly that sequence of warm starts.
#include <vector>

#include "mpc_scenario.hpp"
#include "softjoint/control/mpc/mpc_solver_impl.hpp"

namespace softjoint::bench {

struct SolveInput {
  model::StateVector<double> x;
  model::InputVector<double> u_prev;
  double goal_rad;
};

template <typename Scalar>
control::mpc::Reference<Scalar, 20> scenario_reference(double goal_rad) {
  const auto t = mpc_test::pressure_targets(goal_rad, mpc_test::kStiffnessPressure_kPa);
  return control::mpc::constant_reference<Scalar, 20>(static_cast<Scalar>(t.theta_goal_rad),
                                                      static_cast<Scalar>(t.pressure_target0_kPa),
                                                      static_cast<Scalar>(t.pressure_target1_kPa));
}

template <typename Solver, typename Scalar>
std::vector<SolveInput> record_trace(Solver* solver, double dt_s, double seconds_per_step, double* iae) {
  std::vector<SolveInput> trace;
  *iae = mpc_test::run_closed_loop(
      dt_s, seconds_per_step,
      [&](const model::StateVector<double>& x, const model::InputVector<double>& u, double goal) {
        trace.push_back(SolveInput{x, u, goal});
        const auto& sol = solver->solve(x.cast<Scalar>(), u.cast<Scalar>(), scenario_reference<Scalar>(goal));
        return model::InputVector<double>(sol.first_input.template cast<double>());
      });
  return trace;
}

}  // namespace softjoint::bench
