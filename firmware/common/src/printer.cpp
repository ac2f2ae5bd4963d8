#include "softjoint_fw/printer.hpp"

#include "softjoint_fw/text_format.hpp"

namespace softjoint::fw {

void Printer::labelled(const char* label, const char* number, const char* tolerance) {
  // One write per line: on semihosting every write is a trap into the emulator.
  char buffer[128];
  std::size_t n = 0;
  const auto append = [&](const char* text) {
    while (*text != '\0' && n + 2 < sizeof buffer) buffer[n++] = *text++;
  };
  append(label);
  append(" ");
  append(number);
  if (tolerance != nullptr) {
    append(" ");
    append(tolerance);
  }
  buffer[n++] = '\n';
  buffer[n] = '\0';
  write(buffer);
}

void Printer::value(const char* label, double v) {
  char number[kNumberBufferSize];
  format_scientific(number, sizeof number, v, 9);
  labelled(label, number);
}

void Printer::value_within(const char* label, double v, double abs_tolerance) {
  char number[kNumberBufferSize];
  char tolerance[kNumberBufferSize];
  format_scientific(number, sizeof number, v, 9);
  format_scientific(tolerance, sizeof tolerance, abs_tolerance, 3);
  labelled(label, number, tolerance);
}

void Printer::value(const char* label, std::int64_t v) {
  char number[kNumberBufferSize];
  format_int(number, sizeof number, v);
  labelled(label, number);
}

void Printer::value(const char* label, std::uint64_t v) {
  char number[kNumberBufferSize];
  format_uint(number, sizeof number, v);
  labelled(label, number);
}

void Printer::hex(const char* label, std::uint32_t v) {
  char number[kNumberBufferSize];
  format_hex32(number, sizeof number, v);
  labelled(label, number);
}

void Printer::line(const char* text) {
  write(text);
  write("\n");
}

}  // namespace softjoint::fw
