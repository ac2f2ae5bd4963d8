// fw_mpc_icount: the MPC's cost on the Cortex-M4F (mps2_an386 under qemu-system-arm -icount shift=0), as
// "<label> <value>" lines:
//   mpc.solves, mpc.median_instructions, mpc.p99_instructions, mpc.max_instructions, mpc.iterations_max,
//       mpc.at_cap          over the closed-loop scenario of issue 3 (the paper's steps, 2 s each, the discrete
//                           model as plant, dt = 1/300 s, warm-started; the same solver type as JointController)
//   mpc.cap_solves, mpc.cap_max_instructions
//                           cold starts that run into the cap or the budget: each step of the scenario solved
//                           from an empty active set with the angle limits pulled tight around the state
//   mpc.random_solves, mpc.random_max_instructions, mpc.random_budget_exhausted
//                           cold starts and three warm-started follow-ups on random states, goals, previous
//                           inputs, rate limits and angle limits (loose, tight, impossible), default settings
//   mpc.work_ratio_max      the largest ratio of measured instructions to the work units the solver charged,
//                           over every solve above and the same solves without a budget (must stay below 1:
//                           then the work budget bounds the instructions)
//   mpc.work_ratio_max_large the same over the solves charged more than 150 k units (where the terms in the
//                           active set's size dominate)
//   mpc.budget_exhausted    scenario solves that ran out of the budget
//   tick.instructions       one 1 kHz inner tick's estimation and pressure control: joint filter step + two PID
//                           steps (averaged over 1000 ticks)
// Run: /usr/bin/python3 tools/qemu/run_image.py build/firmware/benchmarks/firmware/../../images/fw_mpc_icount.elf
#include <algorithm>
#include <array>
#include <cstdint>
#include <random>

#include "mpc_scenario.hpp"
#include "softjoint/control/pid.hpp"
#include "softjoint/estimation/joint_filter.hpp"
#include "softjoint/estimation/model_coupling.hpp"
#include "softjoint/joint/joint_controller.hpp"
#include "softjoint_fw/instruction_counter.hpp"
#include "softjoint_fw/semihosting.hpp"

namespace {

using namespace softjoint;
using Mpc = joint::JointController::Mpc;  // the solver the firmware runs
constexpr int kHorizon = 20;
constexpr double kDt_s = 1.0 / 300.0;
constexpr int kPerStep = 600;  // 2 s at 300 Hz
constexpr double kStepsDeg[] = {-60, -30, 0, 30, 60, 30, 0, -30, -60};
constexpr int kSteps = static_cast<int>(sizeof(kStepsDeg) / sizeof(kStepsDeg[0]));
constexpr int kSolves = kSteps * kPerStep;

Mpc g_solver;  // static: it does not belong on the stack
std::array<std::uint32_t, kSolves> g_counts;
volatile float g_sink = 0.0f;
double g_ratio_max = 0.0;
double g_ratio_max_large = 0.0;  // over the solves charged more than 150 k units (the n-dependent terms)

// Solves and counts; keeps the largest instructions / work ratio.
std::uint64_t counted_solve(const model::StateVector<float>& x, const model::InputVector<float>& u,
                            const control::mpc::Reference<float, kHorizon>& ref, const Mpc::Solution** sol) {
  const std::uint64_t n = fw::icount::count([&] { *sol = &g_solver.solve(x, u, ref); });
  if ((*sol)->work > 0) g_ratio_max = std::max(g_ratio_max, static_cast<double>(n) / (*sol)->work);
  if ((*sol)->work > 150000) g_ratio_max_large = std::max(g_ratio_max_large, static_cast<double>(n) / (*sol)->work);
  return n;
}

control::mpc::Reference<float, kHorizon> reference_for(double goal_rad) {
  const auto t = mpc_test::pressure_targets(goal_rad, mpc_test::kStiffnessPressure_kPa);
  return control::mpc::constant_reference<float, kHorizon>(static_cast<float>(t.theta_goal_rad),
                                                           static_cast<float>(t.pressure_target0_kPa),
                                                           static_cast<float>(t.pressure_target1_kPa));
}

double goal_rad(int step) { return kStepsDeg[step] * mpc_test::kPi / 180.0; }

}  // namespace

int main() {
  fw::semihosting::ConsolePrinter out;
  fw::icount::start();
  const model::DiscreteModel<double> model_d = mpc_test::scenario_model(kDt_s);
  const model::DiscreteModel<float> plant = model_d.cast<float>();
  if (g_solver.configure(model_d, {}, {}, {}) != control::mpc::ConfigStatus::kOk) {
    out.value("error.configure", std::int64_t{1});
    return 1;
  }

  // The closed loop, warm-started, every solve counted.
  const auto start = mpc_test::pressure_targets(goal_rad(0), mpc_test::kStiffnessPressure_kPa);
  model::StateVector<float> x(0.0f, static_cast<float>(start.theta_goal_rad),
                              static_cast<float>(start.pressure_target0_kPa),
                              static_cast<float>(start.pressure_target1_kPa));
  model::InputVector<float> u = x.tail<2>();
  int iterations_max = 0;
  int at_cap = 0;
  int exhausted = 0;
  for (int n = 0; n < kSolves; ++n) {
    const auto ref = reference_for(goal_rad(n / kPerStep));
    const Mpc::Solution* sol = nullptr;
    g_counts[static_cast<size_t>(n)] = static_cast<std::uint32_t>(counted_solve(x, u, ref, &sol));
    iterations_max = std::max(iterations_max, sol->iterations);
    at_cap += sol->status == control::mpc::SolveStatus::kIterationCap;
    exhausted += sol->budget_exhausted;
    u = sol->first_input;
    x = plant.step(x, u);
  }
  std::array<std::uint32_t, kSolves>& c = g_counts;
  std::sort(c.begin(), c.end());
  out.value("mpc.solves", std::int64_t{kSolves});
  out.value("mpc.median_instructions", c[c.size() / 2]);
  out.value("mpc.p99_instructions", c[c.size() * 99 / 100]);
  out.value("mpc.max_instructions", c.back());
  out.value("mpc.iterations_max", static_cast<std::int64_t>(iterations_max));
  out.value("mpc.at_cap", static_cast<std::int64_t>(at_cap));
  out.value("mpc.budget_exhausted", static_cast<std::int64_t>(exhausted));

  // Cold starts into the cap: each goal step from rest at the previous goal, empty active set, angle limits
  // 0.05 rad around the state (active along the whole horizon).
  std::uint64_t cap_max = 0;
  int cap_solves = 0;
  for (int s = 1; s < kSteps; ++s) {
    control::mpc::MpcLimits tight;
    const auto from = mpc_test::pressure_targets(goal_rad(s - 1), mpc_test::kStiffnessPressure_kPa);
    tight.theta_min_rad = from.theta_goal_rad - 0.05;
    tight.theta_max_rad = from.theta_goal_rad + 0.05;
    if (g_solver.configure(model_d, {}, tight, {}) != control::mpc::ConfigStatus::kOk) return 1;
    const model::StateVector<float> x0(0.0f, static_cast<float>(from.theta_goal_rad),
                                       static_cast<float>(from.pressure_target0_kPa),
                                       static_cast<float>(from.pressure_target1_kPa));
    const auto ref = reference_for(goal_rad(s));
    const Mpc::Solution* sol = nullptr;
    const std::uint64_t n = counted_solve(x0, x0.tail<2>(), ref, &sol);
    if (sol->status == control::mpc::SolveStatus::kIterationCap) {
      ++cap_solves;
      cap_max = std::max(cap_max, n);
    }
    g_sink = sol->first_input(0);
  }
  out.value("mpc.cap_solves", static_cast<std::int64_t>(cap_solves));
  out.value("mpc.cap_max_instructions", cap_max);

  // Random instances (as tests/unit/mpc/random_problems.hpp, without the reference solver), each solved cold
  // and then three times warm along its own closed loop; with the default budget, and once more without one
  // (for the ratio of instructions to work units on long solves).
  std::mt19937 rng(4321u);
  auto uni = [&rng](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  std::uint64_t random_max = 0;
  int random_solves = 0;
  int random_exhausted = 0;
  constexpr int kRandom = 150;
  for (int i = 0; i < 2 * kRandom; ++i) {
    control::mpc::MpcLimits lim;
    control::mpc::MpcSettings set;
    if (i >= kRandom) {
      set.work_budget = 0;  // unbounded: calibration of the work units only
      set.max_iterations = 400;
    }
    model::StateVector<float> x0(static_cast<float>(uni(-4.0, 4.0)), static_cast<float>(uni(-1.3, 1.3)),
                                 static_cast<float>(uni(0.0, 138.0)), static_cast<float>(uni(0.0, 138.0)));
    lim.pressure_step_max_kPa = uni(2.0, 15.0);
    const double limit_case = uni(0.0, 1.0);
    if (limit_case < 0.4) {
      lim.theta_min_rad = static_cast<double>(x0(model::kTheta)) - uni(0.0, 0.3);
      lim.theta_max_rad = static_cast<double>(x0(model::kTheta)) + uni(0.0, 0.3);
    } else if (limit_case < 0.6) {
      x0(model::kTheta) = static_cast<float>(uni(0.8, 1.3));
      x0(model::kThetaDot) = static_cast<float>(uni(2.0, 6.0));
      lim.theta_min_rad = -1.0;
      lim.theta_max_rad = static_cast<double>(x0(model::kTheta)) - uni(0.2, 0.5);
    }
    const auto ref = reference_for(uni(-1.3, 1.3));
    model::InputVector<float> u0(static_cast<float>(uni(0.0, 137.9)), static_cast<float>(uni(0.0, 137.9)));
    if (g_solver.configure(model_d, {}, lim, set) != control::mpc::ConfigStatus::kOk) return 1;
    for (int k = 0; k < 4; ++k) {
      const Mpc::Solution* sol = nullptr;
      const std::uint64_t n = counted_solve(x0, u0, ref, &sol);
      if (i < kRandom) {
        random_max = std::max(random_max, n);
        ++random_solves;
        random_exhausted += sol->budget_exhausted;
      }
      u0 = sol->first_input;
      x0 = plant.step(x0, u0);
    }
  }
  out.value("mpc.random_solves", static_cast<std::int64_t>(random_solves));
  out.value("mpc.random_max_instructions", random_max);
  out.value("mpc.random_budget_exhausted", static_cast<std::int64_t>(random_exhausted));
  out.value("mpc.work_ratio_max", g_ratio_max);
  out.value("mpc.work_ratio_max_large", g_ratio_max_large);

  // The inner tick's estimation and pressure loops.
  estimation::JointFilterParams<float> filter_params;
  estimation::apply_accel_row(
      estimation::accel_row_from_model<float>(model::continuous_model(mpc_test::scenario_params())), &filter_params);
  estimation::JointFilterState<float> filter = estimation::joint_filter_reset(filter_params, 0.0f);
  estimation::JointFilterInput<float> filter_input;
  filter_input.imu.gyro_z_rad_per_s = 0.001f;
  filter_input.imu.accel_y_m_per_s2 = estimation::kGravity_m_per_s2;
  control::PidParams<float> pid_params;
  pid_params.kp_per_kPa = 0.05f;
  pid_params.ki_per_kPa_s = 0.5f;
  std::array<control::PidState<float>, 2> pid{};
  volatile float p0_kPa = 40.0f;
  volatile float p1_kPa = 60.0f;
  constexpr int kTicks = 1000;
  const std::uint64_t ticks = fw::icount::count([&] {
    for (int i = 0; i < kTicks; ++i) {
      g_sink = estimation::joint_filter_step(filter, filter_params, filter_input, 1e-3f).theta_rad;
      g_sink = control::pid_step(&pid[0], pid_params, 45.0f, p0_kPa, 1e-3f);
      g_sink = control::pid_step(&pid[1], pid_params, 55.0f, p1_kPa, 1e-3f);
    }
  });
  out.value("tick.instructions", ticks / kTicks);
  return 0;
}
