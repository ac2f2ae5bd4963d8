#include "softjoint/joint/joint_state_machine.hpp"

#include <gtest/gtest.h>

#include <cstring>

namespace softjoint::joint {
namespace {

JointStateMachine booted() {
  JointStateMachine sm;
  sm.finish_boot(true);
  return sm;
}

TEST(JointStateMachine, BootsToIdleWithValidParametersAndVents) {
  JointStateMachine sm;
  EXPECT_EQ(sm.state(), JointState::kBoot);
  EXPECT_EQ(sm.safe_action(), SafeAction::kVent);
  EXPECT_EQ(sm.arm(), CommandStatus::kRefusedBooting);
  EXPECT_EQ(sm.set_mode(2), CommandStatus::kRefusedBooting);
  sm.finish_boot(true);
  EXPECT_EQ(sm.state(), JointState::kIdle);
  EXPECT_EQ(sm.safe_action(), SafeAction::kVent);
  EXPECT_TRUE(sm.parameters_writable());
}

TEST(JointStateMachine, InvalidParametersAtBootLatchAFault) {
  JointStateMachine sm;
  sm.finish_boot(false);
  EXPECT_EQ(sm.state(), JointState::kFault);
  EXPECT_EQ(sm.latched_faults(), kFaultInvalidParameters);
  EXPECT_EQ(sm.arm(), CommandStatus::kRefusedFaultLatched);
  EXPECT_EQ(sm.reset_faults(kFaultInvalidParameters), CommandStatus::kRefusedFaultStillActive);
  EXPECT_EQ(sm.reset_faults(0), CommandStatus::kAccepted);
  EXPECT_EQ(sm.state(), JointState::kIdle);
}

TEST(JointStateMachine, ArmSelectModeAndDisarm) {
  JointStateMachine sm = booted();
  EXPECT_EQ(sm.set_mode(static_cast<uint8_t>(ControlMode::kPositionStiffnessMpc)), CommandStatus::kRefusedNotArmed);
  EXPECT_EQ(sm.arm(), CommandStatus::kAccepted);
  EXPECT_EQ(sm.state(), JointState::kArmed);
  EXPECT_FALSE(sm.parameters_writable());
  EXPECT_EQ(sm.safe_action(), SafeAction::kVent);
  EXPECT_EQ(sm.set_mode(static_cast<uint8_t>(ControlMode::kPositionStiffnessMpc)), CommandStatus::kAccepted);
  EXPECT_EQ(sm.state(), JointState::kClosedLoop);
  EXPECT_EQ(sm.mode(), ControlMode::kPositionStiffnessMpc);
  EXPECT_EQ(sm.safe_action(), SafeAction::kNone);
  EXPECT_EQ(sm.set_mode(static_cast<uint8_t>(ControlMode::kVent)), CommandStatus::kAccepted);
  EXPECT_EQ(sm.state(), JointState::kArmed);
  EXPECT_EQ(sm.set_mode(static_cast<uint8_t>(ControlMode::kDirectPressure)), CommandStatus::kAccepted);
  EXPECT_EQ(sm.disarm(), CommandStatus::kAccepted);
  EXPECT_EQ(sm.state(), JointState::kIdle);
  EXPECT_EQ(sm.mode(), ControlMode::kVent);
  EXPECT_TRUE(sm.parameters_writable());
}

TEST(JointStateMachine, UnknownModeIsRefusedAndChangesNothing) {
  JointStateMachine sm = booted();
  ASSERT_EQ(sm.arm(), CommandStatus::kAccepted);
  ASSERT_EQ(sm.set_mode(2), CommandStatus::kAccepted);
  EXPECT_EQ(sm.set_mode(kControlModeCount), CommandStatus::kRefusedInvalidMode);
  EXPECT_EQ(sm.set_mode(255), CommandStatus::kRefusedInvalidMode);
  EXPECT_EQ(sm.mode(), ControlMode::kPositionStiffnessMpc);
  EXPECT_EQ(sm.state(), JointState::kClosedLoop);
}

TEST(JointStateMachine, FaultsLatchVentAndNeedAnExplicitReset) {
  JointStateMachine sm = booted();
  sm.arm();
  sm.set_mode(2);
  sm.latch_faults(0);
  EXPECT_EQ(sm.state(), JointState::kClosedLoop);
  sm.latch_faults(kFaultPressureStale);
  EXPECT_EQ(sm.state(), JointState::kFault);
  EXPECT_EQ(sm.safe_action(), SafeAction::kVent);
  EXPECT_EQ(sm.arm(), CommandStatus::kRefusedFaultLatched);
  EXPECT_EQ(sm.set_mode(2), CommandStatus::kRefusedFaultLatched);
  EXPECT_TRUE(sm.parameters_writable());
  // A disarm keeps the fault latched.
  EXPECT_EQ(sm.disarm(), CommandStatus::kAccepted);
  EXPECT_EQ(sm.state(), JointState::kFault);
  EXPECT_EQ(sm.reset_faults(kFaultPressureStale), CommandStatus::kRefusedFaultStillActive);
  EXPECT_EQ(sm.latched_faults(), kFaultPressureStale);
  EXPECT_EQ(sm.reset_faults(0), CommandStatus::kAccepted);
  EXPECT_EQ(sm.state(), JointState::kIdle);
  EXPECT_EQ(sm.latched_faults(), 0);
}

TEST(JointStateMachine, MpcTroubleAloneHoldsPressuresAnythingElseVents) {
  JointStateMachine sm = booted();
  sm.arm();
  sm.set_mode(2);
  sm.latch_faults(kFaultMpcTrouble);
  EXPECT_EQ(sm.safe_action(), SafeAction::kHoldPressures);
  sm.latch_faults(kFaultOverPressure);
  EXPECT_EQ(sm.safe_action(), SafeAction::kVent);
  EXPECT_EQ(sm.latched_faults(), kFaultMpcTrouble | kFaultOverPressure);
}

TEST(JointStateMachine, EmergencyStopLatchesFromAnyState) {
  JointStateMachine sm = booted();
  sm.emergency_stop();
  EXPECT_EQ(sm.state(), JointState::kFault);
  EXPECT_EQ(sm.latched_faults(), kFaultEmergencyStop);
  EXPECT_EQ(sm.safe_action(), SafeAction::kVent);
}

TEST(JointStateMachine, NamesForTheLog) {
  EXPECT_STREQ(to_string(JointState::kClosedLoop), "closed_loop");
  EXPECT_STREQ(to_string(ControlMode::kBaselineMpc), "mpc2");
  EXPECT_STREQ(to_string(CommandStatus::kRefusedArmed), "refused: disarm first");
  EXPECT_NE(std::strstr(to_string(CommandStatus::kRefusedFaultLatched), "reset"), nullptr);
}

}  // namespace
}  // namespace softjoint::joint
