#pragma once
// A run's log with every value exact (C99 hex floats), one line per row, then the refusals: two runs are
// bit-identical exactly when their exact logs are byte-identical. closed_loop's CSV rounds to 6 digits.

#include <string>

#include "lockstep.hpp"

namespace softjoint::nodes {

bool write_exact_log(const closed_loop::RunLog& log, const std::string& path, std::string* error);

struct LogDifference {
  bool identical = true;
  std::size_t rows_a = 0, rows_b = 0;
  long first_differing_line = -1;  // 1-based; -1 when identical
  double max_theta_difference_rad = 0.0;
};

// Compares two exact logs line by line; max_theta_difference over rows present in both. False if unreadable.
bool compare_exact_logs(const std::string& path_a, const std::string& path_b, LogDifference* out,
                        std::string* error);

}  // namespace softjoint::nodes
