// libFuzzer target: the CAN codec. Each 11-byte record of the input is one frame (id in 2 bytes, any value up to
// 0xFFFF so that reserved and extended-looking ids occur, the DLC byte as is, 8 data bytes). Every frame must get
// a known status; every frame that decodes must re-encode to the same id and the same bits in every used signal
// (the codec's promise, also at the rails), and decoding the re-encoded frame must give the same message.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "fuzz_check.hpp"
#include "softjoint/protocol/message_fields.hpp"
#include "softjoint/protocol/messages.hpp"
#include "softjoint/protocol/signal_packing.hpp"

namespace sp = softjoint::protocol;

namespace {

void check_frame(const sp::CanFrame& frame) {
  sp::Message message;
  const sp::DecodeStatus status = sp::decode(frame, &message);
  SJ_FUZZ_CHECK(static_cast<uint8_t>(status) <= static_cast<uint8_t>(sp::DecodeStatus::kOutOfRange));
  if (status != sp::DecodeStatus::kOk) {
    SJ_FUZZ_CHECK(message.kind == sp::MessageKind::kNone);  // untouched on a refusal
    return;
  }
  const sp::MessageInfo* info = sp::message_info(message.kind);
  SJ_FUZZ_CHECK(info != nullptr);
  SJ_FUZZ_CHECK(info->command == sp::command_of(frame.id));
  sp::CanFrame again;
  SJ_FUZZ_CHECK(sp::encode(message, &again) == sp::EncodeStatus::kOk);
  SJ_FUZZ_CHECK(again.id == frame.id);
  SJ_FUZZ_CHECK(again.dlc == 8);
  SJ_FUZZ_CHECK(sp::detail::load_payload(again) == (sp::detail::load_payload(frame) & info->used_bits));
  // The node-filtered decoder agrees with the dispatch decoder for the frame's own node.
  sp::Message same;
  SJ_FUZZ_CHECK(sp::decode(again, message.node, &same) == sp::DecodeStatus::kOk);
  sp::CanFrame third;
  SJ_FUZZ_CHECK(sp::encode(same, &third) == sp::EncodeStatus::kOk);
  SJ_FUZZ_CHECK(std::memcmp(third.data, again.data, sizeof third.data) == 0 && third.id == again.id);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  constexpr std::size_t kRecord = 11;
  for (std::size_t at = 0; at + kRecord <= size; at += kRecord) {
    sp::CanFrame frame;
    frame.id = static_cast<uint32_t>(data[at] | (data[at + 1] << 8));
    frame.dlc = data[at + 2];
    std::memcpy(frame.data, data + at + 3, 8);
    check_frame(frame);
  }
  return 0;
}
