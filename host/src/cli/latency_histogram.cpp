#include "latency_histogram.hpp"

#include <algorithm>
#include <cmath>

namespace aquavis::cli {

int LatencyHistogram::bin_of(double ms) {
  if (!(ms >= kLowestMs)) return 0;  // also NaN: counted, reported as the smallest value
  if (ms >= kHighestMs) return kBins + 1;
  const int i = int(std::floor(std::log(ms / kLowestMs) / std::log(kBinRatio)));
  return 1 + std::clamp(i, 0, kBins - 1);
}

double LatencyHistogram::centre_of(int bin) { return kLowestMs * std::pow(kBinRatio, double(bin - 1) + 0.5); }

void LatencyHistogram::add(double ms) {
  ++counts_[std::size_t(bin_of(ms))];
  ++count_;
  if (std::isfinite(ms)) {
    sum_ += ms;
    min_ = std::min(min_, ms);
    max_ = std::max(max_, ms);
  }
}

double LatencyHistogram::quantile(double q) const {
  if (count_ == 0 || !(max_ >= min_)) return 0.0;
  const auto rank = std::min<std::uint64_t>(count_ - 1, std::uint64_t(std::max(0.0, q) * double(count_)));
  std::uint64_t seen = 0;
  for (int bin = 0; bin < kBins + 2; ++bin) {
    seen += counts_[std::size_t(bin)];
    if (seen <= rank) continue;
    if (bin == 0) return min_;
    if (bin == kBins + 1) return max_;
    return std::clamp(centre_of(bin), min_, max_);
  }
  return max_;
}

}  // namespace aquavis::cli
