// The fault matrix (./softjoint experiment faults) as a check: every supervised fault is detected and the valves
// are in their safe state within 2 inner ticks of it becoming detectable, nothing but the safe command follows a
// latch, every log is complete, and the faults no check watches are exactly the documented ones (a new check, or
// a lost one, shows here). Detection and timing only: no tracking figure is checked.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "controller_config_file.hpp"
#include "fault_matrix.hpp"
#include "plant_params.hpp"

namespace softjoint::experiments {
namespace {

TEST(FaultMatrix, EverySupervisedFaultReachesTheSafeStateWithinTwoTicks) {
  RunContext ctx;
  std::string error;
  ASSERT_TRUE(closed_loop::load_controller_config(closed_loop::controller_params_path("controller_tuned.ini"), {},
                                                  &ctx.controller, &error))
      << error;
  ctx.plant_file = sim::nominal_plant_params_path();
  std::vector<FaultRow> rows;
  ASSERT_TRUE(run_fault_matrix(ctx, &rows, &error)) << error;
  ASSERT_EQ(rows.size(), 19u);
  std::set<std::string> undetected;
  for (const FaultRow& r : rows) {
    EXPECT_FALSE(r.unsafe_after_latch) << r.name;
    EXPECT_TRUE(r.log_complete) << r.name;
    if (!r.supervised) {
      if (!r.detected) undetected.insert(r.name);
      continue;
    }
    EXPECT_TRUE(r.detected) << r.name;
    ASSERT_TRUE(r.ticks_to_safe_state.has_value()) << r.name;
    EXPECT_LE(*r.ticks_to_safe_state, 2) << r.name;
    EXPECT_GE(*r.ticks_to_safe_state, 0) << r.name << ": safe before it was detectable (the definition is wrong)";
    EXPECT_NE(r.faults, 0) << r.name;
  }
  const std::set<std::string> documented = {"valve_stuck_closed", "valve_leak",     "burst_bladder", "pressure_freeze",
                                            "gyro_bias_step",     "supply_drop",    "torque_pulse"};
  EXPECT_EQ(undetected, documented);
}

}  // namespace
}  // namespace softjoint::experiments
