// Quantiles of a stream of durations in constant memory, for `run`'s summary over runs of days: a
// fixed log-spaced histogram (bins 1 % wide from 1 us to 1000 s, about 2100 counters, 17 KB), not a
// vector of every value (36 MB a day at 15 fps).
//
// Error: a quantile is reported as the geometric centre of the bin that holds the exact nearest-rank
// value, so it is within sqrt(1.01) - 1 = 0.499 % of it for values in [1 us, 1000 s]. Values below
// 1 us share one bin (reported within 1 us: the smallest value seen), values above 1000 s another
// (reported as the largest value seen). Every reported value lies between the smallest and the
// largest value added.
#pragma once
#include <array>
#include <cstdint>
#include <limits>

namespace aquavis::cli {

class LatencyHistogram {
 public:
  static constexpr double kLowestMs = 1e-3;   // 1 us
  static constexpr double kHighestMs = 1e6;   // 1000 s
  static constexpr double kBinRatio = 1.01;   // each bin 1 % wider than the last
  static constexpr double kRelativeError = 0.00499;  // sqrt(kBinRatio) - 1, rounded up
  static constexpr int kBins = 2084;          // ceil(ln(kHighestMs / kLowestMs) / ln(kBinRatio)) + 1

  void add(double ms);
  std::uint64_t count() const { return count_; }
  double mean() const { return count_ ? sum_ / double(count_) : 0.0; }
  // The q-quantile by nearest rank (the value at sorted index min(n - 1, floor(q n))), within the
  // error above; 0 when nothing was added.
  double quantile(double q) const;

 private:
  static int bin_of(double ms);
  static double centre_of(int bin);

  // Bin 0: below kLowestMs; bin kBins + 1: at or above kHighestMs; bins 1..kBins between.
  std::array<std::uint64_t, kBins + 2> counts_{};
  std::uint64_t count_ = 0;
  double sum_ = 0;
  double min_ = std::numeric_limits<double>::infinity(), max_ = -std::numeric_limits<double>::infinity();
};

}  // namespace aquavis::cli
