#pragma once
// SLCAN (the Lawicel CAN232/CANUSB ASCII protocol) for classic 11-bit CAN frames over a byte stream: the link the
// mps2_an386 board (QEMU) speaks on its UART and the plant node's stream transport speaks on the host, so both
// ends share this codec. Pure functions and a fixed-size line buffer: no heap, no clock, bad input is a status.
//
// Lines end with CR ('\r'); a LF is ignored (terminals send CRLF). Frames: "tIIILDD..\r" -- 't', the id as 3 hex
// digits (0x000-0x7FF), the DLC as 1 digit (0-8), then 2 hex digits per data byte (upper or lower case read,
// upper case written). Other lines are commands: one letter and its argument ("O" open, "C" close, "S6" bit
// rate, "V" version, "N" serial number, "F" status flags ...). Replies: CR alone is OK, BEL (0x07) an error.
// Extended ('T') and remote ('r', 'R') frames are recognised and refused (kUnsupported): softjoint uses none.

#include <cstddef>
#include <cstdint>

#include "softjoint/protocol/can_frame.hpp"

namespace softjoint::protocol::slcan {

inline constexpr char kEndOfLine = '\r';
inline constexpr char kError = '\a';
// The longest line: an extended frame "T" + 8 id digits + DLC + 16 data digits (standard frames need 21).
inline constexpr std::size_t kMaxLineLength = 26;
// The longest encoded standard frame, CR included.
inline constexpr std::size_t kMaxFrameChars = 22;

enum class Status : uint8_t {
  kOk = 0,
  kEmpty,           // an empty line (a bare CR: the OK reply)
  kBufferTooSmall,  // encode: the output cannot hold the frame
  kBadId,           // encode: id above 0x7FF; parse: not 3 hex digits
  kBadDlc,          // DLC above 8 (or not a digit)
  kBadLength,       // the line is longer or shorter than its DLC says
  kBadHex,          // a data byte that is not 2 hex digits
  kUnsupported,     // an extended or remote frame
  kLineTooLong,     // more than kMaxLineLength characters before CR (the assembler drops the line)
};

const char* to_string(Status status);

// Writes "tIIIL<data>\r" into out (no terminating NUL). *length gets the number of characters.
Status encode_frame(const CanFrame& frame, char* out, std::size_t capacity, std::size_t* length);

enum class LineKind : uint8_t { kFrame, kCommand };

struct Line {
  LineKind kind = LineKind::kCommand;
  CanFrame frame;           // kFrame
  char command = '\0';      // kCommand: the first character
  const char* argument = nullptr;  // kCommand: the rest of the line (points into the parsed text)
  std::size_t argument_length = 0;
};

// Parses one line without its CR. *out is written only on kOk.
Status parse_line(const char* text, std::size_t length, Line* out);

// Collects bytes into lines. push() returns true when a line is complete (CR, or BEL for an error reply); the
// line is then text()/length() until the next push(). A line longer than kMaxLineLength is dropped whole and
// reported once as overflowed() at its CR.
class LineAssembler {
 public:
  bool push(char c);
  const char* text() const { return buffer_; }
  std::size_t length() const { return complete_length_; }
  bool error_reply() const { return error_reply_; }  // the completed line ended with BEL
  bool overflowed() const { return overflowed_; }     // the completed line was too long (text is empty)

 private:
  char buffer_[kMaxLineLength + 1] = {};
  std::size_t fill_ = 0;
  std::size_t complete_length_ = 0;
  bool error_reply_ = false;
  bool overflowed_ = false;
  bool overflowing_ = false;
};

}  // namespace softjoint::protocol::slcan
