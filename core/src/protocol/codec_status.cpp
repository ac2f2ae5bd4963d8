#include "softjoint/protocol/codec_status.hpp"

namespace softjoint::protocol {

const char* to_string(EncodeStatus status) {
  switch (status) {
    case EncodeStatus::kOk: return "ok";
    case EncodeStatus::kNullOutput: return "null output";
    case EncodeStatus::kBadNode: return "bad node id";
    case EncodeStatus::kNotANumber: return "not a number";
    case EncodeStatus::kOutOfRange: return "out of range";
    case EncodeStatus::kUnknownKind: return "unknown message kind";
  }
  return "invalid status";
}

const char* to_string(DecodeStatus status) {
  switch (status) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kNullOutput: return "null output";
    case DecodeStatus::kReservedId: return "reserved id";
    case DecodeStatus::kUnknownId: return "unknown id";
    case DecodeStatus::kWrongNode: return "wrong node";
    case DecodeStatus::kWrongMessage: return "wrong message";
    case DecodeStatus::kWrongDlc: return "wrong dlc";
    case DecodeStatus::kNotANumber: return "not a number";
    case DecodeStatus::kOutOfRange: return "out of range";
  }
  return "invalid status";
}

}  // namespace softjoint::protocol
