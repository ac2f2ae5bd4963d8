#pragma once
// Minimum, maximum and an approximate median of many work measurements (instructions or cycles), in fixed memory.
//
// The median comes from a logarithmic histogram: values below 16 exactly, above that 16 bins per power of two,
// so a bin is at most 1/16 of its lower bound wide and the reported median (the middle of its bin) is within
// 1/32 (3.1 %) of the true one. The maximum and minimum are exact.

#include <cstdint>

namespace softjoint::fw::app {

class WorkStats {
 public:
  static constexpr int kSubBins = 16;
  static constexpr int kBins = 16 + (32 - 4) * kSubBins;  // every uint32 value has a bin

  void add(uint32_t value);
  uint32_t count() const { return count_; }
  uint32_t min() const { return count_ == 0 ? 0 : min_; }
  uint32_t max() const { return max_; }
  // The middle of the bin holding the lower median (0 when empty).
  uint32_t median() const;

  // Bin index and bounds [lower, lower + width) of a value (public for the unit test).
  static int bin_of(uint32_t value);
  static uint32_t bin_lower(int bin);
  static uint32_t bin_width(int bin);

 private:
  uint32_t bins_[kBins] = {};
  uint32_t count_ = 0;
  uint32_t min_ = 0xFFFFFFFFu;
  uint32_t max_ = 0;
};

}  // namespace softjoint::fw::app
