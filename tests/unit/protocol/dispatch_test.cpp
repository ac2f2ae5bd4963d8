// The tagged Message: encode/decode dispatch by kind and by command.
#include <gtest/gtest.h>

#include "softjoint/protocol/message_fields.hpp"
#include "softjoint/protocol/messages.hpp"

namespace sp = softjoint::protocol;

TEST(ProtocolDispatch, DecodesEachCommandIntoItsMember) {
  sp::Setpoint setpoint;
  setpoint.theta_goal_rad = 0.25f;
  setpoint.stiffness_pressure_kPa = 50.0f;
  sp::CanFrame frame;
  ASSERT_EQ(sp::encode(9, setpoint, &frame), sp::EncodeStatus::kOk);
  sp::Message message;
  ASSERT_EQ(sp::decode(frame, &message), sp::DecodeStatus::kOk);
  EXPECT_EQ(message.kind, sp::MessageKind::kSetpoint);
  EXPECT_EQ(message.node, 9);
  EXPECT_FLOAT_EQ(message.setpoint.theta_goal_rad, 0.25f);
  EXPECT_FLOAT_EQ(message.setpoint.stiffness_pressure_kPa, 50.0f);
  EXPECT_EQ(sp::decode(frame, 10, &message), sp::DecodeStatus::kWrongNode);
  EXPECT_EQ(sp::decode(frame, 9, static_cast<sp::Message*>(nullptr)), sp::DecodeStatus::kNullOutput);
}

TEST(ProtocolDispatch, EncodesTheMemberKindSelects) {
  sp::Message message;
  message.node = 3;
  sp::CanFrame frame;
  EXPECT_EQ(sp::encode(message, &frame), sp::EncodeStatus::kUnknownKind);
  message.kind = sp::MessageKind::kLockstepTick;
  message.lockstep_tick.sequence = 17;
  message.lockstep_tick.time_us = 34000;
  ASSERT_EQ(sp::encode(message, &frame), sp::EncodeStatus::kOk);
  EXPECT_EQ(frame.id, sp::make_id(3, sp::LockstepTick::kCommand));
  sp::LockstepTick tick;
  ASSERT_EQ(sp::decode(frame, 3, &tick), sp::DecodeStatus::kOk);
  EXPECT_EQ(tick.sequence, 17u);
  EXPECT_EQ(tick.time_us, 34000u);
  message.kind = static_cast<sp::MessageKind>(200);
  EXPECT_EQ(sp::encode(message, &frame), sp::EncodeStatus::kUnknownKind);
}

TEST(ProtocolDispatch, EveryKindRoundTripsWithDefaults) {
  for (uint8_t k = 1; k < sp::kMessageKindCount; ++k) {
    sp::Message message;
    message.kind = static_cast<sp::MessageKind>(k);
    message.node = sp::kNodeMax;
    sp::CanFrame frame;
    ASSERT_EQ(sp::encode(message, &frame), sp::EncodeStatus::kOk) << int{k};
    sp::Message back;
    ASSERT_EQ(sp::decode(frame, sp::kNodeMax, &back), sp::DecodeStatus::kOk) << int{k};
    EXPECT_EQ(back.kind, message.kind);
    EXPECT_TRUE(sp::is_known_command(sp::command_of(frame.id)));
  }
  EXPECT_FALSE(sp::is_known_command(0));
  EXPECT_FALSE(sp::is_known_command(0x1F));
}

TEST(ProtocolDispatch, IdHelpersFollowTheLayout) {
  EXPECT_EQ(sp::make_id(1, 1), 0x021u);
  EXPECT_EQ(sp::make_id(55, 0x1F), 0x6FFu);
  EXPECT_EQ(sp::node_of(0x6FF), 55);
  EXPECT_EQ(sp::command_of(0x6FF), 0x1F);
  EXPECT_TRUE(sp::is_reserved_id(0x000));
  EXPECT_FALSE(sp::is_reserved_id(0x001));
  EXPECT_FALSE(sp::is_reserved_id(0x6FF));
  EXPECT_TRUE(sp::is_reserved_id(0x700));
  EXPECT_TRUE(sp::is_reserved_id(0x800));
  EXPECT_FALSE(sp::is_valid_node(0));
  EXPECT_TRUE(sp::is_valid_node(1));
  EXPECT_TRUE(sp::is_valid_node(55));
  EXPECT_FALSE(sp::is_valid_node(56));
}
