// libFuzzer target: the SLCAN codec. The input is a byte stream fed to the line assembler; every completed line
// is parsed. A frame line that parses must encode back to a line that parses to the same frame, and that line
// must equal the input line up to the case of its hex digits. Every encoded frame fits kMaxFrameChars.
#include <cctype>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fuzz_check.hpp"
#include "softjoint/protocol/slcan.hpp"

namespace sl = softjoint::protocol::slcan;

namespace {

void check_line(const char* text, std::size_t length) {
  SJ_FUZZ_CHECK(length <= sl::kMaxLineLength);
  sl::Line line;
  const sl::Status status = sl::parse_line(text, length, &line);
  SJ_FUZZ_CHECK(static_cast<uint8_t>(status) <= static_cast<uint8_t>(sl::Status::kLineTooLong));
  if (status != sl::Status::kOk) return;
  if (line.kind == sl::LineKind::kCommand) {
    SJ_FUZZ_CHECK(length >= 1 && line.command == text[0]);
    SJ_FUZZ_CHECK(line.argument_length + 1 == length);
    return;
  }
  SJ_FUZZ_CHECK(line.frame.id <= 0x7FF && line.frame.dlc <= 8);
  char out[sl::kMaxFrameChars];
  std::size_t n = 0;
  SJ_FUZZ_CHECK(sl::encode_frame(line.frame, out, sizeof out, &n) == sl::Status::kOk);
  SJ_FUZZ_CHECK(n >= 1 && n <= sl::kMaxFrameChars && out[n - 1] == sl::kEndOfLine);
  SJ_FUZZ_CHECK(n - 1 == length);
  SJ_FUZZ_CHECK(text[0] == out[0]);
  for (std::size_t i = 1; i < length; ++i) {
    SJ_FUZZ_CHECK(std::toupper(static_cast<unsigned char>(text[i])) == static_cast<unsigned char>(out[i]));
  }
  sl::Line again;
  SJ_FUZZ_CHECK(sl::parse_line(out, n - 1, &again) == sl::Status::kOk);
  SJ_FUZZ_CHECK(again.kind == sl::LineKind::kFrame && again.frame.id == line.frame.id &&
                again.frame.dlc == line.frame.dlc);
  SJ_FUZZ_CHECK(std::memcmp(again.frame.data, line.frame.data, line.frame.dlc) == 0);
  // A buffer one character too small is refused, never overrun.
  SJ_FUZZ_CHECK(sl::encode_frame(line.frame, out, n - 1, &n) == sl::Status::kBufferTooSmall);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  sl::LineAssembler assembler;
  for (std::size_t i = 0; i < size; ++i) {
    if (!assembler.push(static_cast<char>(data[i]))) continue;
    if (assembler.overflowed()) {
      SJ_FUZZ_CHECK(assembler.length() == 0);
      continue;
    }
    check_line(assembler.text(), assembler.length());
  }
  // The whole input as one line, without the assembler.
  if (size <= sl::kMaxLineLength) check_line(reinterpret_cast<const char*>(data), size);
  return 0;
}
