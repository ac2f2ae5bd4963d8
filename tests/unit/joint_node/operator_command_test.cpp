// joint::apply_operator_command, the one mapping of operator commands onto JointController calls (JointNode and
// the in-process closed loop both use it): each command reaches the controller call it names, with its values
// and time, and gets that call's verdict; anything else is not applied.
#include "softjoint/joint/operator_command.hpp"

#include <gtest/gtest.h>

#include <memory>

namespace softjoint::joint {
namespace {

namespace proto = protocol;

// A tick at rest (the status is assembled by the tick: a command shows there after it).
void tick(JointController* c, uint64_t now_us) {
  TickInputs in;
  in.now_us = now_us;
  in.pressure_fresh = in.imu_fresh = true;
  in.pressure_kPa[0] = in.pressure_kPa[1] = 20.0f;
  in.imu.accel_y_m_per_s2 = 9.80665f;
  c->tick(in);
}

// A controller that is configured, has fresh sensors and ticked once (idle), so arming is allowed.
std::unique_ptr<JointController> idle_controller() {
  auto c = std::make_unique<JointController>();
  EXPECT_EQ(c->configure(ControllerConfig{}), ConfigError::kOk);
  tick(c.get(), 1000);
  return c;
}

TEST(OperatorCommand, EachCommandIsItsControllerCallWithItsValues) {
  auto direct = idle_controller();
  auto mapped = idle_controller();
  CommandStatus status = CommandStatus::kRefusedOutOfRange;
  proto::Message m;

  m.kind = proto::MessageKind::kArmRequest;
  m.arm_request.action = proto::ArmAction::kArm;
  ASSERT_TRUE(apply_operator_command(mapped.get(), m, 2000, &status));
  EXPECT_EQ(status, direct->arm(2000));
  EXPECT_EQ(status, CommandStatus::kAccepted);
  tick(mapped.get(), 2500);
  tick(direct.get(), 2500);
  EXPECT_EQ(mapped->status().state, direct->status().state);

  m.kind = proto::MessageKind::kSetMode;
  m.set_mode.mode = proto::ControlMode::kMpc;
  ASSERT_TRUE(apply_operator_command(mapped.get(), m, 3000, &status));
  EXPECT_EQ(status, direct->set_mode(static_cast<uint8_t>(ControlMode::kPositionStiffnessMpc), 3000));
  tick(mapped.get(), 3500);
  tick(direct.get(), 3500);
  EXPECT_EQ(mapped->status().mode, ControlMode::kPositionStiffnessMpc);

  m.kind = proto::MessageKind::kSetpoint;
  m.setpoint.theta_goal_rad = 0.3f;
  m.setpoint.stiffness_pressure_kPa = 50.0f;
  ASSERT_TRUE(apply_operator_command(mapped.get(), m, 4000, &status));
  EXPECT_EQ(status, direct->set_setpoint(0.3f, 50.0f, 4000));
  tick(mapped.get(), 4500);
  tick(direct.get(), 4500);
  EXPECT_EQ(mapped->status().theta_goal_rad, 0.3f);
  EXPECT_EQ(mapped->status().stiffness_pressure_kPa, 50.0f);

  m.kind = proto::MessageKind::kSetpointStiffness;
  m.setpoint_stiffness.theta_goal_rad = -0.2f;
  m.setpoint_stiffness.stiffness_Nm_per_rad = 1.5f;
  ASSERT_TRUE(apply_operator_command(mapped.get(), m, 5000, &status));
  EXPECT_EQ(status, direct->set_setpoint_stiffness(-0.2f, 1.5f, 5000));
  tick(mapped.get(), 5500);
  tick(direct.get(), 5500);
  EXPECT_EQ(mapped->status().theta_goal_rad, direct->status().theta_goal_rad);
  EXPECT_EQ(mapped->status().stiffness_pressure_kPa, direct->status().stiffness_pressure_kPa);

  m.kind = proto::MessageKind::kDirectPressure;
  m.direct_pressure.pressure_d0_kPa = 30.0f;
  m.direct_pressure.pressure_d1_kPa = 40.0f;
  ASSERT_TRUE(apply_operator_command(mapped.get(), m, 6000, &status));
  EXPECT_EQ(status, direct->set_direct_pressures(30.0f, 40.0f, 6000));

  m.kind = proto::MessageKind::kOperatorHeartbeat;
  ASSERT_TRUE(apply_operator_command(mapped.get(), m, 7000, &status));
  EXPECT_EQ(status, CommandStatus::kAccepted);

  m.kind = proto::MessageKind::kArmRequest;
  m.arm_request.action = proto::ArmAction::kDisarm;
  ASSERT_TRUE(apply_operator_command(mapped.get(), m, 8000, &status));
  EXPECT_EQ(status, direct->disarm(8000));
  tick(mapped.get(), 8500);
  tick(direct.get(), 8500);
  EXPECT_EQ(mapped->status().state, JointState::kIdle);

  m.kind = proto::MessageKind::kEmergencyStop;
  ASSERT_TRUE(apply_operator_command(mapped.get(), m, 9000, &status));
  EXPECT_EQ(status, CommandStatus::kAccepted);
  direct->emergency_stop();
  tick(mapped.get(), 9500);
  tick(direct.get(), 9500);
  EXPECT_EQ(mapped->status().state, JointState::kFault);
  EXPECT_EQ(mapped->status().latched_faults, direct->status().latched_faults);

  m.kind = proto::MessageKind::kArmRequest;
  m.arm_request.action = proto::ArmAction::kClearFaults;
  ASSERT_TRUE(apply_operator_command(mapped.get(), m, 10000, &status));
  EXPECT_EQ(status, direct->reset_faults(10000));
  tick(mapped.get(), 10500);
  tick(direct.get(), 10500);
  EXPECT_EQ(mapped->status().state, direct->status().state);
}

TEST(OperatorCommand, AModeThatIsNoneIsTheStateMachinesToRefuse) {
  auto c = idle_controller();
  proto::Message m;
  m.kind = proto::MessageKind::kSetMode;
  m.set_mode.mode = static_cast<proto::ControlMode>(200);
  CommandStatus status = CommandStatus::kAccepted;
  ASSERT_TRUE(apply_operator_command(c.get(), m, 2000, &status));
  EXPECT_NE(status, CommandStatus::kAccepted);
}

TEST(OperatorCommand, OtherMessagesAreNotApplied) {
  auto c = idle_controller();
  const JointState before = c->status().state;
  for (proto::MessageKind kind : {proto::MessageKind::kHeartbeat, proto::MessageKind::kParamRequest,
                                  proto::MessageKind::kVersionRequest, proto::MessageKind::kValveCommand,
                                  proto::MessageKind::kLockstepTick, proto::MessageKind::kNone}) {
    proto::Message m;
    m.kind = kind;
    CommandStatus status = CommandStatus::kRefusedArmed;
    EXPECT_FALSE(apply_operator_command(c.get(), m, 2000, &status)) << static_cast<int>(kind);
    EXPECT_EQ(status, CommandStatus::kRefusedArmed);  // untouched
  }
  EXPECT_EQ(c->status().state, before);
}

}  // namespace
}  // namespace softjoint::joint
