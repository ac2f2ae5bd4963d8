#include "softjoint_fw/app/work_stats.hpp"

namespace softjoint::fw::app {

int WorkStats::bin_of(uint32_t value) {
  if (value < 16u) return static_cast<int>(value);
  int msb = 31;
  while ((value >> msb) == 0u) --msb;  // msb >= 4 here
  const uint32_t sub = (value >> (msb - 4)) & 15u;
  return 16 + (msb - 4) * kSubBins + static_cast<int>(sub);
}

uint32_t WorkStats::bin_lower(int bin) {
  if (bin < 16) return static_cast<uint32_t>(bin);
  const int octave = (bin - 16) / kSubBins;  // msb - 4
  const uint32_t sub = static_cast<uint32_t>((bin - 16) % kSubBins);
  return (16u + sub) << octave;
}

uint32_t WorkStats::bin_width(int bin) { return bin < 16 ? 1u : (1u << ((bin - 16) / kSubBins)); }

void WorkStats::add(uint32_t value) {
  ++bins_[bin_of(value)];
  ++count_;
  if (value < min_) min_ = value;
  if (value > max_) max_ = value;
}

uint32_t WorkStats::median() const {
  if (count_ == 0) return 0;
  const uint32_t rank = (count_ - 1) / 2;  // 0-based rank of the lower median
  uint32_t seen = 0;
  for (int b = 0; b < kBins; ++b) {
    seen += bins_[b];
    if (seen > rank) {
      if (b < 16) return static_cast<uint32_t>(b);
      return bin_lower(b) + bin_width(b) / 2u;
    }
  }
  return max_;
}

}  // namespace softjoint::fw::app
