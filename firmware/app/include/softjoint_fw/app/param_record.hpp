#pragma once
// The persisted parameters and the record that stores them, the same on every medium: the stm32f405's flash
// sector (firmware/boards/stm32f405/param_flash.cpp erases and programs it) and the Linux controller node's file
// (sim_host/nodes/linux_port.cpp). Pure encoding, host-tested (tests/unit/fw_app/param_record_test.cpp).
//
// Record (little-endian, 32-bit words, as the Cortex-M4 stores them):
//   word 0  magic 0x52504A53 ("SJPR")
//   word 1  schema version [15:0] (protocol::kParamSchemaVersion), reserved [31:16] = 0
//   word 2  payload length in bytes (a multiple of 4, at most kMaxPayloadBytes)
//   ...     payload
//   last    CRC-32 (IEEE 802.3: reflected polynomial 0xEDB88320, init and final xor 0xFFFFFFFF) of everything
//           before it. Software CRC rather than the STM32 CRC unit: the host tools can check a dumped record.
// Payload: one 8-byte entry per persisted parameter that differs from the image's default (JointApp stores only
// what the operator changed: an image with new defaults keeps the operator's choices and takes the rest): id [15:0],
// reserved [31:16] = 0, then the value as float32 (the bus's type; a value set over the bus is exact in it).

#include <cstddef>
#include <cstdint>

namespace softjoint::fw::app {

uint32_t crc32_ieee(const uint8_t* data, size_t size, uint32_t crc = 0);

inline constexpr uint32_t kParamRecordMagic = 0x52504A53U;
inline constexpr size_t kParamRecordHeaderBytes = 12;
// Every writable parameter of the table, changed at once (tests/unit/fw_app checks persisted_parameter_count()),
// with room for new ones.
inline constexpr size_t kMaxParamEntries = 112;
inline constexpr size_t kParamEntryBytes = 8;
inline constexpr size_t kMaxPayloadBytes = kMaxParamEntries * kParamEntryBytes;
inline constexpr size_t kMaxParamRecordBytes = kParamRecordHeaderBytes + kMaxPayloadBytes + 4;

enum class ParamRecordStatus : uint8_t {
  kOk = 0,
  kErased,          // the sector holds no record (reads as 0xFF): first boot
  kBadMagic,        // something else is there
  kWrongSchema,     // a record from an older (or newer) firmware's parameter table
  kBadLength,       // length not a multiple of the entry size or beyond the maximum / the buffer
  kBadCrc,          // corrupt (interrupted write, worn cell)
  kBufferTooSmall,  // encode: the output cannot hold the record
  kTooManyEntries,
  kBadEntry,        // a payload entry with nonzero reserved bits or a non-finite value
};

const char* to_string(ParamRecordStatus status);

// One persisted parameter: an (id, value) pair of the bus's parameter table (core's joint/parameter_table.hpp).
struct ParameterEntry {
  uint16_t id = 0;
  float value = 0.0f;
};
// The changed parameters as JointApp stores and restores them.
struct ParameterRecord {
  static constexpr int kCapacity = static_cast<int>(kMaxParamEntries);
  int count = 0;
  ParameterEntry entries[kCapacity];
};

// Writes the record for entries[0..count) under schema into out (capacity bytes); *size gets its length.
ParamRecordStatus encode_param_record(uint16_t schema, const ParameterEntry* entries, size_t count, uint8_t* out,
                                      size_t capacity, size_t* size);

// Checks the record in data[0..size) (size may exceed the record: a whole sector) against expected_schema and
// fills entries (capacity kMaxParamEntries is always enough); *count gets the number of entries.
ParamRecordStatus decode_param_record(const uint8_t* data, size_t size, uint16_t expected_schema,
                                      ParameterEntry* entries, size_t capacity, size_t* count);

}  // namespace softjoint::fw::app
