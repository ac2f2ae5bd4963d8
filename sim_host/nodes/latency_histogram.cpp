#include "latency_histogram.hpp"

#include <cinttypes>

namespace softjoint::nodes {

void LatencyHistogram::add(int64_t latency_ns) {
  if (latency_ns < 0) latency_ns = 0;
  std::size_t us = static_cast<std::size_t>(latency_ns / 1000);
  if (us >= bins_.size()) us = bins_.size() - 1;
  ++bins_[us];
  if (count_ == 0 || latency_ns < min_ns_) min_ns_ = latency_ns;
  if (latency_ns > max_ns_) max_ns_ = latency_ns;
  sum_ns_ += latency_ns;
  ++count_;
}

int64_t LatencyHistogram::percentile_us(double fraction) const {
  if (count_ == 0) return 0;
  const double target = fraction * static_cast<double>(count_);
  uint64_t seen = 0;
  for (std::size_t i = 0; i < bins_.size(); ++i) {
    seen += bins_[i];
    if (static_cast<double>(seen) >= target) return static_cast<int64_t>(i);
  }
  return static_cast<int64_t>(bins_.size() - 1);
}

void LatencyHistogram::print(std::FILE* out) const {
  std::fprintf(out, "# Histogram (wake-up latency, 1 us bins; last bin = that many us or more)\n");
  for (std::size_t i = 0; i < bins_.size(); ++i) {
    if (bins_[i] != 0) std::fprintf(out, "%06zu %" PRIu64 "\n", i, bins_[i]);
  }
  std::fprintf(out, "# Total: %" PRIu64 "\n", count_);
  std::fprintf(out, "# Min Latencies: %" PRId64 " us\n", min_ns() / 1000);
  std::fprintf(out, "# Avg Latencies: %.1f us\n", avg_ns() / 1000.0);
  std::fprintf(out, "# Max Latencies: %" PRId64 " us\n", max_ns_ / 1000);
  std::fprintf(out, "# 99%% / 99.9%%: %" PRId64 " / %" PRId64 " us\n", percentile_us(0.99), percentile_us(0.999));
  std::fprintf(out, "# Missed deadlines: %" PRIu64 "\n", missed_);
}

}  // namespace softjoint::nodes
