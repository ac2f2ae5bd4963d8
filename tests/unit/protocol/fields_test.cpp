// Name-based field access used by the text tools.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "softjoint/protocol/message_fields.hpp"

namespace sp = softjoint::protocol;

TEST(ProtocolFields, InfosMatchTheStructs) {
  for (uint8_t k = 1; k < sp::kMessageKindCount; ++k) {
    const sp::MessageInfo* info = sp::message_info(static_cast<sp::MessageKind>(k));
    ASSERT_NE(info, nullptr);
    EXPECT_EQ(info->kind, static_cast<sp::MessageKind>(k));
    EXPECT_EQ(sp::find_message_info(info->name), info);
  }
  EXPECT_EQ(sp::message_info(sp::MessageKind::kNone), nullptr);
  EXPECT_EQ(sp::message_info(static_cast<sp::MessageKind>(sp::kMessageKindCount)), nullptr);
  EXPECT_EQ(sp::find_message_info("no_such_message"), nullptr);
  EXPECT_EQ(sp::find_message_info(nullptr), nullptr);
  const sp::MessageInfo* setpoint = sp::find_message_info("setpoint");
  ASSERT_NE(setpoint, nullptr);
  EXPECT_EQ(setpoint->command, sp::Setpoint::kCommand);
  ASSERT_EQ(setpoint->field_count, 2);
  EXPECT_STREQ(setpoint->fields[0].name, "theta_goal_rad");
  EXPECT_STREQ(setpoint->fields[1].unit, "kPa");
  EXPECT_STREQ(setpoint->bus, "system");
  EXPECT_STREQ(sp::find_message_info("valve_command")->bus, "plant");
  EXPECT_EQ(sp::find_message_info("emergency_stop")->field_count, 0);
}

TEST(ProtocolFields, SetAndGetReachTheStructMembers) {
  sp::Message message;
  message.kind = sp::MessageKind::kHeartbeat;
  ASSERT_TRUE(sp::set_field(&message, 0, 3.0));  // state
  ASSERT_TRUE(sp::set_field(&message, 2, 4294967295.0));  // error_bits keeps all 32 bits
  ASSERT_TRUE(sp::set_field(&message, 3, 1.0));
  EXPECT_EQ(message.heartbeat.state, sp::JointState::kClosedLoop);
  EXPECT_EQ(message.heartbeat.error_bits, 0xFFFFFFFFu);
  EXPECT_TRUE(message.heartbeat.loop_overrun);
  double value = 0.0;
  ASSERT_TRUE(sp::get_field(message, 2, &value));
  EXPECT_EQ(value, 4294967295.0);
  ASSERT_TRUE(sp::get_field(message, 0, &value));
  EXPECT_EQ(value, 3.0);
  ASSERT_TRUE(sp::set_field(&message, 4, 1.0));  // mpc_budget_exhausted
  EXPECT_TRUE(message.heartbeat.mpc_budget_exhausted);
  ASSERT_TRUE(sp::set_field(&message, 6, 1.0));  // reset_cause (an enum, listed after counter)
  EXPECT_EQ(message.heartbeat.reset_cause, sp::ResetCause::kWatchdog);
  ASSERT_TRUE(sp::set_field(&message, 6, 2.0));  // not a ResetCause: the encoder refuses it
  sp::CanFrame refused;
  message.node = 1;
  EXPECT_EQ(sp::encode(message, &refused), sp::EncodeStatus::kOutOfRange);
  ASSERT_TRUE(sp::set_field(&message, 6, 0.0));
  ASSERT_TRUE(sp::set_field(&message, 7, 2.0));  // stored_params (an enum, listed last)
  EXPECT_EQ(message.heartbeat.stored_params, sp::StoredParams::kRefused);
  ASSERT_TRUE(sp::set_field(&message, 7, 4.0));  // not a StoredParams: the encoder refuses it
  EXPECT_EQ(sp::encode(message, &refused), sp::EncodeStatus::kOutOfRange);
  ASSERT_TRUE(sp::set_field(&message, 7, 0.0));
  EXPECT_FALSE(sp::get_field(message, 8, &value));
  EXPECT_FALSE(sp::get_field(message, 0, nullptr));

  EXPECT_FALSE(sp::set_field(&message, 5, 2.5));   // counter is an integer
  EXPECT_FALSE(sp::set_field(&message, 5, 256.0));  // and 8 bits
  EXPECT_FALSE(sp::set_field(&message, 3, 2.0));   // bool
  EXPECT_FALSE(sp::set_field(&message, 0, NAN));
  EXPECT_FALSE(sp::set_field(&message, 9, 0.0));
  EXPECT_FALSE(sp::set_field(nullptr, 0, 0.0));

  message.kind = sp::MessageKind::kValveCommand;
  ASSERT_TRUE(sp::set_field(&message, 1, -0.5));
  EXPECT_EQ(message.valve_command.valve_1, -0.5f);
  ASSERT_TRUE(sp::set_field(&message, 0, 1e300));  // no UB: saturates to inf, which encode refuses
  EXPECT_TRUE(std::isinf(message.valve_command.valve_0));
  sp::CanFrame frame;
  message.node = 1;
  EXPECT_EQ(sp::encode(message, &frame), sp::EncodeStatus::kNotANumber);

  message.kind = sp::MessageKind::kNone;
  EXPECT_FALSE(sp::set_field(&message, 0, 0.0));
  EXPECT_FALSE(sp::get_field(message, 0, &value));
}
