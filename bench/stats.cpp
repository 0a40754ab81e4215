// Order statistics of per-frame times: sort a copy, read ranks.
#include "stats.hpp"

#include <algorithm>
#include <cstddef>

namespace aquavis::bench {
namespace {

std::vector<double> sorted_copy(std::span<const double> values) {
  std::vector<double> v(values.begin(), values.end());
  std::sort(v.begin(), v.end());
  return v;
}

double median_of_sorted(const std::vector<double>& v) {
  if (v.empty()) return 0;
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double percentile_of_sorted(const std::vector<double>& v, int percent) {
  if (v.empty()) return 0;
  const std::size_t p = std::size_t(std::clamp(percent, 1, 100));
  const std::size_t rank = (p * v.size() + 99) / 100;  // ceil(p n / 100), >= 1
  return v[std::min(rank, v.size()) - 1];
}

}  // namespace

double median(std::span<const double> values) { return median_of_sorted(sorted_copy(values)); }

double percentile(std::span<const double> values, int percent) {
  return percentile_of_sorted(sorted_copy(values), percent);
}

Summary summarize(std::span<const double> values) {
  const auto v = sorted_copy(values);
  return {median_of_sorted(v), percentile_of_sorted(v, 95), percentile_of_sorted(v, 99)};
}

}  // namespace aquavis::bench
