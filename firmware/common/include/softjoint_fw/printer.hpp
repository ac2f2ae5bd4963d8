#pragma once
// A line-oriented text sink that the self-check and the benchmarks write through. The firmware implements it with
// semihosting, the host with stdout; the formatting itself is shared (text_format.hpp), so both print identically.
//
// Lines have the form "<label> <number>\n" (or "<label> <number> <abs_tolerance>\n"), which is what
// tests/firmware/compare_selfcheck.py parses.

#include <cstddef>
#include <cstdint>

namespace softjoint::fw {

class Printer {
 public:
  // Writes a NUL-terminated string as is.
  virtual void write(const char* text) = 0;

  // "<label> <value>\n"; floats and doubles with 9 significant digits (round-trips a float).
  void value(const char* label, double v);
  void value(const char* label, float v) { value(label, static_cast<double>(v)); }
  void value(const char* label, std::int64_t v);
  void value(const char* label, std::int32_t v) { value(label, static_cast<std::int64_t>(v)); }
  void value(const char* label, std::uint64_t v);
  void value(const char* label, std::uint32_t v) { value(label, static_cast<std::uint64_t>(v)); }
  void value(const char* label, bool v) { value(label, static_cast<std::int64_t>(v ? 1 : 0)); }
  // "<label> <value> <abs_tolerance>\n": a real number that the self-check comparison accepts within
  // abs_tolerance (instead of its default, 1e-3 relative + 1e-6 absolute). For results that are only defined to a
  // known accuracy, e.g. an iterative solver's output to its stopping tolerance times its scaling.
  void value_within(const char* label, double v, double abs_tolerance);
  void value_within(const char* label, float v, float abs_tolerance) {
    value_within(label, static_cast<double>(v), static_cast<double>(abs_tolerance));
  }
  // "<label> 0x%08x\n" (register dumps in fault reports).
  void hex(const char* label, std::uint32_t v);
  // "<text>\n"
  void line(const char* text);

 protected:
  ~Printer() = default;  // not deleted through a base pointer; no virtual destructor (it would want operator delete)

 private:
  void labelled(const char* label, const char* number, const char* tolerance = nullptr);
};

}  // namespace softjoint::fw
