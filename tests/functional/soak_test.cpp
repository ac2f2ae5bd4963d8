// A short soak (./softjoint experiment soak --hours H runs the long one): five simulated minutes of random
// operator traffic and plant faults with recoveries through the JointNode, every check of the soak at zero, and
// enough of each kind of event that the checks had something to check.
#include <gtest/gtest.h>

#include "controller_config_file.hpp"
#include "plant_params.hpp"
#include "soak.hpp"

namespace softjoint::experiments {
namespace {

TEST(Soak, FiveSimulatedMinutesWithEveryEventExplained) {
  RunContext ctx;
  std::string error;
  ASSERT_TRUE(closed_loop::load_controller_config(closed_loop::controller_params_path("controller_tuned.ini"), {},
                                                  &ctx.controller, &error))
      << error;
  ctx.plant_file = sim::nominal_plant_params_path();
  ctx.seed = 7;
  SoakResult r;
  ASSERT_TRUE(run_soak(ctx, 5.0 / 60.0, &r, &error)) << error;
  for (const SoakEvent& e : r.unexpected) ADD_FAILURE() << "t = " << e.t_s << " s: " << e.what;
  for (const std::string& m : r.mismatches) ADD_FAILURE() << m;
  EXPECT_TRUE(r.pass());
  EXPECT_EQ(r.ticks, 300000u);
  EXPECT_EQ(r.unexpected_faults, 0u);
  EXPECT_EQ(r.nan_ticks, 0u);
  EXPECT_EQ(r.pressure_over_limit, 0u);
  EXPECT_EQ(r.armed_param_set_accepted, 0u);
  EXPECT_EQ(r.acks, r.acks_expected);
  EXPECT_EQ(r.param_responses, r.param_responses_expected);
  EXPECT_EQ(r.heartbeats, r.heartbeats_expected);
  // The run exercised what it checks.
  EXPECT_GT(r.plant_faults, 3u);
  EXPECT_GT(r.latches, 0u);
  EXPECT_EQ(r.recoveries, r.latches);
  EXPECT_GE(r.garbage_frames, 50u);
  EXPECT_GT(r.floods, 10u);
  EXPECT_GT(r.param_sets_armed, 10u);
  EXPECT_GT(r.param_sets_disarmed_accepted, 0u);
  EXPECT_GT(r.mpc_ticks, 10000u);
}

TEST(Soak, RefusesAnImpossibleDuration) {
  RunContext ctx;
  SoakResult r;
  std::string error;
  EXPECT_FALSE(run_soak(ctx, 0.0, &r, &error));
  EXPECT_FALSE(error.empty());
}

}  // namespace
}  // namespace softjoint::experiments
