// Random frames through the dispatch decoder (run under ASan/UBSan in the host preset): every frame gets a status,
// and every frame that decodes re-encodes to the same id and the same bits in every used signal. That last
// property checks all messages at once, including the scaled-integer paths at random raw values.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>

#include "softjoint/protocol/message_fields.hpp"
#include "softjoint/protocol/messages.hpp"
#include "softjoint/protocol/signal_packing.hpp"

namespace sp = softjoint::protocol;

namespace {

bool known_status(sp::DecodeStatus s) { return static_cast<uint8_t>(s) <= static_cast<uint8_t>(sp::DecodeStatus::kOutOfRange); }

// Decodes `frame`; if it is valid, checks that encoding the result reproduces it. Returns the status.
sp::DecodeStatus check_frame(const sp::CanFrame& frame) {
  sp::Message message;
  const sp::DecodeStatus status = sp::decode(frame, &message);
  EXPECT_TRUE(known_status(status));
  if (status != sp::DecodeStatus::kOk) {
    EXPECT_EQ(message.kind, sp::MessageKind::kNone);  // untouched
    return status;
  }
  const sp::MessageInfo* info = sp::message_info(message.kind);
  EXPECT_NE(info, nullptr);
  if (info == nullptr) return status;
  EXPECT_EQ(info->command, sp::command_of(frame.id));
  sp::CanFrame again;
  EXPECT_EQ(sp::encode(message, &again), sp::EncodeStatus::kOk);
  EXPECT_EQ(again.id, frame.id);
  EXPECT_EQ(again.dlc, 8);
  EXPECT_EQ(sp::detail::load_payload(again), sp::detail::load_payload(frame) & info->used_bits)
      << info->name << " id " << frame.id;
  return status;
}

}  // namespace

TEST(ProtocolFuzz, RandomFramesGetAStatusAndValidOnesReencodeExactly) {
  std::mt19937 rng(12345u);
  std::uniform_int_distribution<uint32_t> any_id(0, 0x900);
  std::uniform_int_distribution<int> any_dlc(0, 15);
  std::uniform_int_distribution<int> byte(0, 255);
  int ok = 0;
  for (int i = 0; i < 20000; ++i) {
    sp::CanFrame frame;
    frame.id = any_id(rng);
    frame.dlc = static_cast<uint8_t>(any_dlc(rng));
    for (uint8_t& b : frame.data) b = static_cast<uint8_t>(byte(rng));
    if (check_frame(frame) == sp::DecodeStatus::kOk) ++ok;
  }
  EXPECT_GT(ok, 0);  // some random frames are valid, so the re-encode branch ran
}

TEST(ProtocolFuzz, EveryMessageDecodesSomeRandomPayloads) {
  // Valid header, payload bytes zero half the time so that scaled fields land in range often.
  std::mt19937 rng(777u);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> coin(0, 1);
  std::uniform_int_distribution<int> node(sp::kNodeMin, sp::kNodeMax);
  for (uint8_t kind = 1; kind < sp::kMessageKindCount; ++kind) {
    const sp::MessageInfo* info = sp::message_info(static_cast<sp::MessageKind>(kind));
    ASSERT_NE(info, nullptr);
    int ok = 0;
    int refused = 0;
    for (int i = 0; i < 3000; ++i) {
      sp::CanFrame frame;
      frame.id = sp::make_id(static_cast<uint8_t>(node(rng)), info->command);
      frame.dlc = 8;
      for (uint8_t& b : frame.data) b = coin(rng) ? static_cast<uint8_t>(byte(rng)) : 0;
      const sp::DecodeStatus status = check_frame(frame);
      if (status == sp::DecodeStatus::kOk) {
        ++ok;
      } else {
        ++refused;
        EXPECT_TRUE(status == sp::DecodeStatus::kOutOfRange || status == sp::DecodeStatus::kNotANumber)
            << info->name << ": " << sp::to_string(status);
      }
    }
    EXPECT_GT(ok, 0) << info->name;
    (void)refused;
  }
}
