#pragma once
// Wake-up latency of a periodic loop, as cyclictest reports it: a histogram in 1 us bins (the last bin collects
// everything above), min / avg / max, and the cycles that missed their deadline (woke or finished more than one
// period late).

#include <cstdint>
#include <cstdio>
#include <vector>

namespace softjoint::nodes {

class LatencyHistogram {
 public:
  explicit LatencyHistogram(int bins_us = 10000) : bins_(static_cast<std::size_t>(bins_us > 1 ? bins_us : 2), 0) {}

  // latency_ns: how late the loop woke after its deadline (negative values count as 0).
  void add(int64_t latency_ns);
  void add_missed() { ++missed_; }

  uint64_t count() const { return count_; }
  uint64_t missed() const { return missed_; }
  int64_t min_ns() const { return count_ ? min_ns_ : 0; }
  int64_t max_ns() const { return max_ns_; }
  double avg_ns() const { return count_ ? static_cast<double>(sum_ns_) / static_cast<double>(count_) : 0.0; }
  // Cycles in bin us (the last bin: at least that many us).
  uint64_t bin(std::size_t us) const { return us < bins_.size() ? bins_[us] : 0; }
  std::size_t bins() const { return bins_.size(); }
  // The smallest latency (us) that at least fraction of the cycles did not exceed.
  int64_t percentile_us(double fraction) const;

  // "# Histogram" with the non-empty bins, then the summary lines (cyclictest's layout).
  void print(std::FILE* out) const;

 private:
  std::vector<uint64_t> bins_;
  uint64_t count_ = 0;
  uint64_t missed_ = 0;
  int64_t min_ns_ = 0;
  int64_t max_ns_ = 0;
  int64_t sum_ns_ = 0;
};

}  // namespace softjoint::nodes
