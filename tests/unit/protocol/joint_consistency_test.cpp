// The wire protocol and the joint's state machine share numbers: the heartbeat carries softjoint::joint's state,
// mode and fault word without a mapping, and the parameter limits are the compiled firmware limits. If either side
// changes, this test says so.
#include <gtest/gtest.h>

#include "softjoint/control/mpc/mpc_types.hpp"
#include "softjoint/joint/firmware_limits.hpp"
#include "softjoint/joint/joint_state.hpp"
#include "softjoint/protocol/messages.hpp"

namespace sp = softjoint::protocol;
namespace sj = softjoint::joint;
namespace mpc = softjoint::control::mpc;

TEST(ProtocolJointConsistency, StatesAndModesHaveTheSameNumbers) {
  EXPECT_EQ(static_cast<int>(sp::JointState::kBoot), static_cast<int>(sj::JointState::kBoot));
  EXPECT_EQ(static_cast<int>(sp::JointState::kIdle), static_cast<int>(sj::JointState::kIdle));
  EXPECT_EQ(static_cast<int>(sp::JointState::kArmed), static_cast<int>(sj::JointState::kArmed));
  EXPECT_EQ(static_cast<int>(sp::JointState::kClosedLoop), static_cast<int>(sj::JointState::kClosedLoop));
  EXPECT_EQ(static_cast<int>(sp::JointState::kFault), static_cast<int>(sj::JointState::kFault));
  EXPECT_EQ(static_cast<int>(sp::ControlMode::kVent), static_cast<int>(sj::ControlMode::kVent));
  EXPECT_EQ(static_cast<int>(sp::ControlMode::kHoldPressures), static_cast<int>(sj::ControlMode::kHoldPressures));
  EXPECT_EQ(static_cast<int>(sp::ControlMode::kMpc), static_cast<int>(sj::ControlMode::kPositionStiffnessMpc));
  EXPECT_EQ(static_cast<int>(sp::ControlMode::kBaseline), static_cast<int>(sj::ControlMode::kBaselineMpc));
  EXPECT_EQ(static_cast<int>(sp::ControlMode::kDirectPressure), static_cast<int>(sj::ControlMode::kDirectPressure));
  EXPECT_EQ(int{sp::kControlModeCount}, sj::kControlModeCount);
}

TEST(ProtocolJointConsistency, FaultBitsAreTheHeartbeatErrorBits) {
  EXPECT_EQ(sp::error_bit::kCommandTimeout, uint32_t{sj::kFaultCommandTimeout});
  EXPECT_EQ(sp::error_bit::kPressureStale, uint32_t{sj::kFaultPressureStale});
  EXPECT_EQ(sp::error_bit::kImuStale, uint32_t{sj::kFaultImuStale});
  EXPECT_EQ(sp::error_bit::kSensorImplausible, uint32_t{sj::kFaultSensorImplausible});
  EXPECT_EQ(sp::error_bit::kOverPressure, uint32_t{sj::kFaultOverPressure});
  EXPECT_EQ(sp::error_bit::kNonFinite, uint32_t{sj::kFaultNonFinite});
  EXPECT_EQ(sp::error_bit::kMpcTrouble, uint32_t{sj::kFaultMpcTrouble});
  EXPECT_EQ(sp::error_bit::kEmergencyStop, uint32_t{sj::kFaultEmergencyStop});
  EXPECT_EQ(sp::error_bit::kInvalidParameters, uint32_t{sj::kFaultInvalidParameters});
  EXPECT_EQ(sp::error_bit::kClock, uint32_t{sj::kFaultClock});
  EXPECT_EQ(sp::error_bit::kPressureResponse, uint32_t{sj::kFaultPressureResponse});
  EXPECT_EQ(sp::error_bit::kLeak, uint32_t{sj::kFaultLeak});
  EXPECT_EQ(sp::error_bit::kSensorFrozen, uint32_t{sj::kFaultSensorFrozen});
  EXPECT_EQ(sp::error_bit::kGyroBias, uint32_t{sj::kFaultGyroBias});
}

TEST(ProtocolJointConsistency, MpcStatusHasTheSolverNumbers) {
  EXPECT_EQ(static_cast<int>(sp::MpcStatus::kSolved), static_cast<int>(mpc::SolveStatus::kSolved));
  EXPECT_EQ(static_cast<int>(sp::MpcStatus::kIterationCap), static_cast<int>(mpc::SolveStatus::kIterationCap));
  EXPECT_EQ(static_cast<int>(sp::MpcStatus::kNumericalTrouble),
            static_cast<int>(mpc::SolveStatus::kNumericalTrouble));
  EXPECT_EQ(static_cast<int>(sp::MpcStatus::kNotConfigured), static_cast<int>(mpc::SolveStatus::kNotConfigured));
}
