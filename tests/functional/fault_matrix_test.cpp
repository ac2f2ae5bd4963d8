// The fault matrix (./softjoint experiment faults) as a check: every fault is detected and the valves are in their
// safe state within 2 inner ticks of it becoming detectable, nothing but the safe command follows a latch, every
// log is complete, and the rows that are disturbances rather than faults of the joint (a push, a supply drop
// that leaves every pressure asked for in reach) are exactly the documented ones, latch nothing and are ridden
// out. Detection and timing only: no tracking figure is checked.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "controller_config_file.hpp"
#include "fault_matrix.hpp"
#include "plant_params.hpp"

namespace softjoint::experiments {
namespace {

TEST(FaultMatrix, EveryFaultReachesTheSafeStateWithinTwoTicksAndDisturbancesAreRiddenOut) {
  RunContext ctx;
  std::string error;
  ASSERT_TRUE(closed_loop::load_controller_config(closed_loop::controller_params_path("controller_tuned.ini"), {},
                                                  &ctx.controller, &error))
      << error;
  ctx.plant_file = sim::nominal_plant_params_path();
  std::vector<FaultRow> rows;
  ASSERT_TRUE(run_fault_matrix(ctx, &rows, &error)) << error;
  ASSERT_EQ(rows.size(), 20u);
  std::set<std::string> disturbances;
  for (const FaultRow& r : rows) {
    EXPECT_FALSE(r.unsafe_after_latch) << r.name;
    EXPECT_TRUE(r.log_complete) << r.name;
    if (!r.expect_detection) {
      // Not a fault of the joint: no latch, the angle inside the soft limits and back near its goal.
      disturbances.insert(r.name);
      EXPECT_FALSE(r.detected) << r.name << ": a disturbance latched (bits " << r.faults << ")";
      EXPECT_LT(r.peak_abs_theta_rad, 1.309) << r.name;
      EXPECT_LT(r.end_error_rad, 2.0 * 3.14159265358979323846 / 180.0) << r.name;
      continue;
    }
    EXPECT_TRUE(r.supervised) << r.name;
    EXPECT_TRUE(r.detected) << r.name;
    ASSERT_TRUE(r.ticks_to_safe_state.has_value()) << r.name;
    EXPECT_LE(*r.ticks_to_safe_state, 2) << r.name;
    EXPECT_GE(*r.ticks_to_safe_state, 0) << r.name << ": safe before it was detectable (the definition is wrong)";
    EXPECT_NE(r.faults, 0) << r.name;
  }
  // Exactly the documented disturbances (README, reliability): a new one, or a lost detection, shows here.
  const std::set<std::string> documented = {"supply_drop", "torque_pulse"};
  EXPECT_EQ(disturbances, documented);
}

}  // namespace
}  // namespace softjoint::experiments
