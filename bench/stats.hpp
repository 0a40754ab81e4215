// Order statistics of per-frame times.
#pragma once
#include <span>
#include <vector>

namespace aquavis::bench {

struct Summary {
  double median = 0;  // middle value; mean of the two middle values when the count is even
  double p95 = 0;     // nearest rank: the value at index ceil(0.95 n) - 1 of the sorted values
  double p99 = 0;     // nearest rank, as p95 (the maximum below 100 values)
};

// All are 0 for an empty list.
Summary summarize(std::span<const double> values);
double median(std::span<const double> values);
// Nearest-rank percentile, percent in (0, 100]: sorted[ceil(percent/100 * n) - 1] (computed in integers
// for whole percents so that 95% of 20 values is index 18, never 19 through rounding).
double percentile(std::span<const double> values, int percent);

}  // namespace aquavis::bench
