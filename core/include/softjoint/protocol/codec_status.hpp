#pragma once
// What the CAN codec says about a frame it was asked to encode or decode. Bad input is data: every path through
// the codec ends in one of these, never in an exception or undefined behaviour.

#include <cstdint>

namespace softjoint::protocol {

enum class EncodeStatus : uint8_t {
  kOk = 0,
  kNullOutput,   // the output pointer was null
  kBadNode,      // node id outside kNodeMin..kNodeMax
  kNotANumber,   // a float field is NaN or infinite
  kOutOfRange,   // a field is outside the signal's [min, max] (or not a value of its enum)
  kUnknownKind,  // Message::kind names no message
};

enum class DecodeStatus : uint8_t {
  kOk = 0,
  kNullOutput,    // the output pointer was null
  kReservedId,    // 0x000, 0x700 and up, or not an 11-bit id: never produced, always refused
  kUnknownId,     // no message has this command, or the node field is 0
  kWrongNode,     // a valid message for another node than the one asked for
  kWrongMessage,  // a valid message of another kind than the struct asked for
  kWrongDlc,      // every softjoint frame has 8 data bytes
  kNotANumber,    // a float32 signal carries NaN or infinity
  kOutOfRange,    // a signal's raw value is outside its [min, max] (or not a value of its enum)
};

const char* to_string(EncodeStatus status);
const char* to_string(DecodeStatus status);

}  // namespace softjoint::protocol
