// JointController's split tick (tick_inner + solve_mpc_step), the firmware's scheduling: the request carries
// exactly what the inline solve uses, results apply late and only to the mode run they were solved for, a failed
// solve is handled like the inline one, and the closed loop still reaches its goal with the added latency.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "linear_test_plant.hpp"
#include "softjoint/joint/joint_controller.hpp"

namespace softjoint::joint {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

class SplitTest : public ::testing::Test {
 protected:
  void SetUp() override {
    config_.joint.stiffness_Nm_per_rad = 25.0;
    plant_.joint = config_.joint;
    ASSERT_EQ(a_->configure(config_), ConfigError::kOk);
  }
  // Advances the plant and the clock one tick with the given valve commands.
  TickInputs next_inputs() {
    now_us_ += 1000;
    if (now_us_ % 100000 == 0) a_->operator_alive(now_us_);
    return plant_.sense(now_us_);
  }
  void run_inline(int ticks) {
    for (int k = 0; k < ticks; ++k) {
      const TickOutputs out = a_->tick(next_inputs());
      plant_.step(out.valve_command, 1e-3);
    }
  }
  void arm_into(JointController* c, ControlMode mode) {
    ASSERT_EQ(c->arm(now_us_), CommandStatus::kAccepted);
    ASSERT_EQ(c->set_mode(static_cast<uint8_t>(mode), now_us_), CommandStatus::kAccepted);
  }

  ControllerConfig config_;
  std::unique_ptr<JointController> a_ = std::make_unique<JointController>();
  test::LinearTestPlant plant_;
  uint64_t now_us_ = 1000000;
};

TEST_F(SplitTest, WithoutAnMpcModeTheSplitTickEqualsTheCombinedOne) {
  auto b = std::make_unique<JointController>();
  ASSERT_EQ(b->configure(config_), ConfigError::kOk);
  run_inline(0);
  for (int k = 0; k < 400; ++k) {
    const TickInputs in = next_inputs();
    if (k == 10) {
      arm_into(a_.get(), ControlMode::kDirectPressure);
      arm_into(b.get(), ControlMode::kDirectPressure);
      ASSERT_EQ(a_->set_direct_pressures(40.0f, 25.0f, now_us_), CommandStatus::kAccepted);
      ASSERT_EQ(b->set_direct_pressures(40.0f, 25.0f, now_us_), CommandStatus::kAccepted);
    }
    if (k == 200) {
      ASSERT_EQ(a_->set_mode(static_cast<uint8_t>(ControlMode::kHoldPressures), now_us_), CommandStatus::kAccepted);
      ASSERT_EQ(b->set_mode(static_cast<uint8_t>(ControlMode::kHoldPressures), now_us_), CommandStatus::kAccepted);
    }
    const TickOutputs oa = a_->tick(in);
    MpcRequest q;
    const TickOutputs ob = b->tick_inner(in, nullptr, &q);
    ASSERT_FALSE(ob.mpc_requested);
    ASSERT_EQ(oa.valve_command[0], ob.valve_command[0]) << k;
    ASSERT_EQ(oa.valve_command[1], ob.valve_command[1]) << k;
    ASSERT_EQ(oa.desired_pressure_kPa[0], ob.desired_pressure_kPa[0]) << k;
    plant_.step(oa.valve_command, 1e-3);
  }
  EXPECT_EQ(b->status().state, JointState::kClosedLoop);
}

TEST_F(SplitTest, TheRequestCarriesExactlyWhatTheInlineSolveUses) {
  run_inline(20);
  arm_into(a_.get(), ControlMode::kPositionStiffnessMpc);
  ASSERT_EQ(a_->set_setpoint(static_cast<float>(20.0 * kDegToRad), 40.0f, now_us_), CommandStatus::kAccepted);
  run_inline(50);
  int compared = 0;
  for (int k = 0; k < 12; ++k) {
    const TickInputs in = next_inputs();
    // b: a copy of a before this tick, run split; a: the combined tick.
    auto b = std::make_unique<JointController>(*a_);
    const TickOutputs oa = a_->tick(in);
    MpcRequest q;
    const TickOutputs ob = b->tick_inner(in, nullptr, &q);
    ASSERT_EQ(oa.mpc_ran, ob.mpc_requested) << k;
    if (ob.mpc_requested) {
      EXPECT_EQ(q.mode, ControlMode::kPositionStiffnessMpc);
      EXPECT_EQ(q.theta_rad, b->status().theta_rad);
      EXPECT_EQ(q.pressure_kPa[1], b->status().pressure_kPa[1]);
      EXPECT_EQ(q.theta_goal_rad, static_cast<float>(20.0 * kDegToRad));
      const MpcResult r = b->solve_mpc_step(q);
      ASSERT_TRUE(r.usable);
      EXPECT_EQ(r.desired_kPa[0], oa.desired_pressure_kPa[0]);
      EXPECT_EQ(r.desired_kPa[1], oa.desired_pressure_kPa[1]);
      EXPECT_EQ(r.iterations, a_->status().mpc_iterations);
      EXPECT_EQ(r.sequence, q.sequence);
      ++compared;
    } else {
      EXPECT_EQ(oa.valve_command[0], ob.valve_command[0]);
    }
    plant_.step(oa.valve_command, 1e-3);
  }
  EXPECT_EQ(compared, 4);  // every mpc_period_ticks = 3 ticks
}

TEST_F(SplitTest, ResultsApplyLateAndStartTheNextRequestFromThem) {
  run_inline(20);
  arm_into(a_.get(), ControlMode::kPositionStiffnessMpc);
  ASSERT_EQ(a_->set_setpoint(static_cast<float>(10.0 * kDegToRad), 40.0f, now_us_), CommandStatus::kAccepted);
  MpcRequest q;
  TickOutputs out = a_->tick_inner(next_inputs(), nullptr, &q);
  ASSERT_TRUE(out.mpc_requested);  // mode entry solves in its first tick
  EXPECT_TRUE(q.reset_mpc_warm_start);
  EXPECT_FALSE(out.mpc_ran);
  const uint32_t solves = a_->status().mpc_solves;
  MpcResult r = a_->solve_mpc_step(q);
  ASSERT_TRUE(r.usable);
  // Two ticks later the result arrives; the loops track it from that tick on.
  MpcRequest none;
  out = a_->tick_inner(next_inputs(), nullptr, &none);
  EXPECT_FALSE(out.mpc_requested);
  out = a_->tick_inner(next_inputs(), &r, &none);
  EXPECT_TRUE(out.mpc_ran);
  EXPECT_EQ(out.desired_pressure_kPa[0], r.desired_kPa[0]);
  EXPECT_EQ(out.desired_pressure_kPa[1], r.desired_kPa[1]);
  EXPECT_EQ(a_->status().mpc_solves, solves + 1);
  EXPECT_EQ(a_->status().mpc_status, r.status);
  // The next request (tick 3 of the mode run) starts from the P_D that result set, without a warm-start reset.
  out = a_->tick_inner(next_inputs(), nullptr, &q);
  ASSERT_TRUE(out.mpc_requested);
  EXPECT_EQ(q.previous_desired_kPa[0], r.desired_kPa[0]);
  EXPECT_FALSE(q.reset_mpc_warm_start);
  EXPECT_EQ(q.sequence, r.sequence + 1);
}

TEST_F(SplitTest, AResultOfAModeRunThatWasLeftIsDropped) {
  run_inline(20);
  arm_into(a_.get(), ControlMode::kPositionStiffnessMpc);
  MpcRequest q;
  ASSERT_TRUE(a_->tick_inner(next_inputs(), nullptr, &q).mpc_requested);
  const MpcResult r = a_->solve_mpc_step(q);
  ASSERT_EQ(a_->set_mode(static_cast<uint8_t>(ControlMode::kHoldPressures), now_us_), CommandStatus::kAccepted);
  MpcRequest none;
  const TickOutputs held = a_->tick_inner(next_inputs(), nullptr, &none);
  ASSERT_EQ(a_->set_mode(static_cast<uint8_t>(ControlMode::kPositionStiffnessMpc), now_us_), CommandStatus::kAccepted);
  // Back in the MPC mode, but a new run: the old result must not apply.
  const TickOutputs out = a_->tick_inner(next_inputs(), &r, &q);
  EXPECT_FALSE(out.mpc_ran);
  EXPECT_TRUE(out.mpc_requested);
  EXPECT_TRUE(q.reset_mpc_warm_start);
  EXPECT_GT(q.epoch, r.epoch);
  (void)held;
}

TEST_F(SplitTest, AnUnusableResultLatchesMpcTroubleAndHoldsTheLastSafePressures) {
  run_inline(20);
  arm_into(a_.get(), ControlMode::kPositionStiffnessMpc);
  MpcRequest q;
  ASSERT_TRUE(a_->tick_inner(next_inputs(), nullptr, &q).mpc_requested);
  MpcResult r = a_->solve_mpc_step(q);
  MpcRequest none;
  const TickOutputs before = a_->tick_inner(next_inputs(), &r, &none);
  ASSERT_TRUE(before.mpc_ran);
  r.usable = false;
  r.status = control::mpc::SolveStatus::kNumericalTrouble;
  r.desired_kPa[0] = r.desired_kPa[1] = 999.0f;
  const TickOutputs out = a_->tick_inner(next_inputs(), &r, &none);
  EXPECT_NE(a_->status().latched_faults & kFaultMpcTrouble, 0);
  EXPECT_EQ(a_->status().state, JointState::kFault);
  EXPECT_EQ(out.desired_pressure_kPa[0], before.desired_pressure_kPa[0]);
  EXPECT_EQ(out.desired_pressure_kPa[1], before.desired_pressure_kPa[1]);
}

TEST_F(SplitTest, TheBaselineModeRunsThroughTheSplitToo) {
  run_inline(20);
  arm_into(a_.get(), ControlMode::kBaselineMpc);
  MpcRequest q;
  ASSERT_TRUE(a_->tick_inner(next_inputs(), nullptr, &q).mpc_requested);
  EXPECT_EQ(q.mode, ControlMode::kBaselineMpc);
  EXPECT_TRUE(q.reset_baseline_warm_start);
  EXPECT_EQ(q.baseline_input_rad, a_->status().theta_rad);  // mode entry: the angle held now
  const MpcResult r = a_->solve_mpc_step(q);
  EXPECT_TRUE(r.usable);
  MpcRequest none;
  const TickOutputs out = a_->tick_inner(next_inputs(), &r, &none);
  EXPECT_TRUE(out.mpc_ran);
  EXPECT_EQ(out.desired_pressure_kPa[0], r.desired_kPa[0]);
}

TEST_F(SplitTest, TheSplitClosedLoopReachesTheAngleGoalWithOneTickOfLatency) {
  run_inline(20);
  arm_into(a_.get(), ControlMode::kPositionStiffnessMpc);
  ASSERT_EQ(a_->set_setpoint(static_cast<float>(30.0 * kDegToRad), 40.0f, now_us_), CommandStatus::kAccepted);
  MpcResult pending;
  bool has_pending = false;
  int solves = 0;
  for (int k = 0; k < 3000; ++k) {
    MpcRequest q;
    const TickOutputs out = a_->tick_inner(next_inputs(), has_pending ? &pending : nullptr, &q);
    has_pending = false;
    if (out.mpc_requested) {
      pending = a_->solve_mpc_step(q);  // "in the background": delivered at the next tick
      has_pending = true;
      ++solves;
    }
    plant_.step(out.valve_command, 1e-3);
  }
  EXPECT_EQ(a_->status().state, JointState::kClosedLoop);
  EXPECT_EQ(a_->status().latched_faults, 0);
  EXPECT_NEAR(plant_.theta, 30.0 * kDegToRad, 2.0 * kDegToRad);
  EXPECT_EQ(solves, 1000);
}

}  // namespace
}  // namespace softjoint::joint
