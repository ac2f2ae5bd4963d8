#pragma once
// The fuzz targets' invariant check: a violated invariant prints where and aborts, which libFuzzer (and the
// corpus replay driver) report as a finding with the input that caused it.
#include <cstdio>
#include <cstdlib>

#define SJ_FUZZ_CHECK(cond)                                                               \
  do {                                                                                    \
    if (!(cond)) {                                                                        \
      std::fprintf(stderr, "fuzz invariant violated: %s (%s:%d)\n", #cond, __FILE__, __LINE__); \
      std::abort();                                                                       \
    }                                                                                     \
  } while (0)
