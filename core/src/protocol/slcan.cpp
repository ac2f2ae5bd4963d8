#include "softjoint/protocol/slcan.hpp"

namespace softjoint::protocol::slcan {
namespace {

constexpr char kHexDigits[] = "0123456789ABCDEF";

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

}  // namespace

const char* to_string(Status status) {
  switch (status) {
    case Status::kOk: return "ok";
    case Status::kEmpty: return "empty line";
    case Status::kBufferTooSmall: return "output buffer too small";
    case Status::kBadId: return "bad CAN id";
    case Status::kBadDlc: return "bad DLC";
    case Status::kBadLength: return "line length does not match the DLC";
    case Status::kBadHex: return "bad hex digit in the data";
    case Status::kUnsupported: return "extended or remote frame (unsupported)";
    case Status::kLineTooLong: return "line too long";
  }
  return "unknown";
}

Status encode_frame(const CanFrame& frame, char* out, std::size_t capacity, std::size_t* length) {
  if (frame.id > 0x7FFu) return Status::kBadId;
  if (frame.dlc > kMaxClassicCanPayload) return Status::kBadDlc;
  const std::size_t n = 1 + 3 + 1 + 2u * frame.dlc + 1;
  if (out == nullptr || length == nullptr || capacity < n) return Status::kBufferTooSmall;
  std::size_t i = 0;
  out[i++] = 't';
  out[i++] = kHexDigits[(frame.id >> 8) & 0xFu];
  out[i++] = kHexDigits[(frame.id >> 4) & 0xFu];
  out[i++] = kHexDigits[frame.id & 0xFu];
  out[i++] = static_cast<char>('0' + frame.dlc);
  for (int b = 0; b < frame.dlc; ++b) {
    out[i++] = kHexDigits[frame.data[b] >> 4];
    out[i++] = kHexDigits[frame.data[b] & 0xFu];
  }
  out[i++] = kEndOfLine;
  *length = i;
  return Status::kOk;
}

Status parse_line(const char* text, std::size_t length, Line* out) {
  if (length == 0 || text == nullptr) return Status::kEmpty;
  if (length > kMaxLineLength) return Status::kLineTooLong;
  const char c = text[0];
  if (c == 'T' || c == 'r' || c == 'R') return Status::kUnsupported;
  if (c != 't') {
    Line line;
    line.kind = LineKind::kCommand;
    line.command = c;
    line.argument = text + 1;
    line.argument_length = length - 1;
    *out = line;
    return Status::kOk;
  }
  if (length < 5) return Status::kBadLength;
  uint32_t id = 0;
  for (std::size_t k = 1; k <= 3; ++k) {
    const int v = hex_value(text[k]);
    if (v < 0) return Status::kBadId;
    id = (id << 4) | static_cast<uint32_t>(v);
  }
  if (id > 0x7FFu) return Status::kBadId;
  if (text[4] < '0' || text[4] > '8') return Status::kBadDlc;
  const int dlc = text[4] - '0';
  if (length != 5u + 2u * static_cast<std::size_t>(dlc)) return Status::kBadLength;
  Line line;
  line.kind = LineKind::kFrame;
  line.frame.id = id;
  line.frame.dlc = static_cast<uint8_t>(dlc);
  for (int b = 0; b < dlc; ++b) {
    const int hi = hex_value(text[5 + 2 * b]);
    const int lo = hex_value(text[6 + 2 * b]);
    if (hi < 0 || lo < 0) return Status::kBadHex;
    line.frame.data[b] = static_cast<uint8_t>((hi << 4) | lo);
  }
  *out = line;
  return Status::kOk;
}

bool LineAssembler::push(char c) {
  if (c == '\n') return false;
  if (c == kEndOfLine || c == kError) {
    overflowed_ = overflowing_;
    complete_length_ = overflowing_ ? 0 : fill_;
    buffer_[complete_length_] = '\0';
    error_reply_ = c == kError;
    fill_ = 0;
    overflowing_ = false;
    return true;
  }
  if (fill_ >= kMaxLineLength) {
    overflowing_ = true;
  } else {
    buffer_[fill_++] = c;
  }
  return false;
}

}  // namespace softjoint::protocol::slcan
