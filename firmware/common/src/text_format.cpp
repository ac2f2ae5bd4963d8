#include "softjoint_fw/text_format.hpp"

namespace softjoint::fw {
namespace {

// Appends characters while there is room for them and the terminating NUL.
class Writer {
 public:
  Writer(char* out, std::size_t size) : out_(out), size_(size) {
    if (size_ > 0) out_[0] = '\0';
  }
  void put(char c) {
    if (length_ + 1 < size_) {
      out_[length_++] = c;
      out_[length_] = '\0';
    }
  }
  void put(const char* text) {
    while (*text != '\0') put(*text++);
  }
  // Decimal digits of `value`, at least `min_digits` of them (zero padded).
  void put_decimal(std::uint64_t value, int min_digits = 1) {
    char digits[20];
    int count = 0;
    do {
      digits[count++] = static_cast<char>('0' + value % 10U);
      value /= 10U;
    } while (value != 0U);
    while (count < min_digits && count < 20) digits[count++] = '0';
    while (count > 0) put(digits[--count]);
  }
  std::size_t length() const { return length_; }

 private:
  char* out_;
  std::size_t size_;
  std::size_t length_ = 0;
};

std::uint64_t power_of_ten(int exponent) {
  std::uint64_t p = 1;
  for (int i = 0; i < exponent; ++i) p *= 10U;
  return p;
}

}  // namespace

std::size_t format_uint(char* out, std::size_t size, std::uint64_t value) {
  Writer w(out, size);
  w.put_decimal(value);
  return w.length();
}

std::size_t format_int(char* out, std::size_t size, std::int64_t value) {
  Writer w(out, size);
  // Negate in unsigned arithmetic so that INT64_MIN does not overflow.
  std::uint64_t magnitude = static_cast<std::uint64_t>(value);
  if (value < 0) {
    w.put('-');
    magnitude = ~magnitude + 1U;
  }
  w.put_decimal(magnitude);
  return w.length();
}

std::size_t format_hex32(char* out, std::size_t size, std::uint32_t value) {
  static const char kHex[] = "0123456789abcdef";
  Writer w(out, size);
  w.put("0x");
  for (int shift = 28; shift >= 0; shift -= 4) w.put(kHex[(value >> shift) & 0xFU]);
  return w.length();
}

std::size_t format_scientific(char* out, std::size_t size, double value, int significant_digits) {
  Writer w(out, size);
  if (significant_digits < 1) significant_digits = 1;
  if (significant_digits > 17) significant_digits = 17;
  if (value != value) {  // NaN; no <cmath> so that the header set stays minimal
    w.put("nan");
    return w.length();
  }
  if (value < 0.0 || (value == 0.0 && 1.0 / value < 0.0)) {
    w.put('-');
    value = -value;
  }
  if (value > 1.7976931348623157e308) {
    w.put("inf");
    return w.length();
  }
  int exponent = 0;
  std::uint64_t digits = 0;
  if (value != 0.0) {
    // Bring the value into [1, 10): big steps first so that at most ~20 multiplications touch it.
    while (value >= 1e16) { value /= 1e16; exponent += 16; }
    while (value >= 10.0) { value /= 10.0; ++exponent; }
    while (value < 1e-16) { value *= 1e16; exponent -= 16; }
    while (value < 1.0) { value *= 10.0; --exponent; }
    const std::uint64_t scale = power_of_ten(significant_digits - 1);
    digits = static_cast<std::uint64_t>(value * static_cast<double>(scale) + 0.5);
    if (digits >= scale * 10U) {  // rounding carried into a new digit: 9.999... -> 10.00...
      digits /= 10U;
      ++exponent;
    }
  }
  char mantissa[20];
  int count = 0;
  for (int i = 0; i < significant_digits; ++i) {
    mantissa[count++] = static_cast<char>('0' + digits % 10U);
    digits /= 10U;
  }
  w.put(mantissa[--count]);
  if (count > 0) w.put('.');
  while (count > 0) w.put(mantissa[--count]);
  w.put('e');
  w.put(exponent < 0 ? '-' : '+');
  w.put_decimal(static_cast<std::uint64_t>(exponent < 0 ? -exponent : exponent), 2);
  return w.length();
}

}  // namespace softjoint::fw
