// run's summary keeps its stage times in constant memory (cli/latency_histogram.hpp): a million adds
// change no size, and the quantiles stay within the stated error of the exact nearest-rank values.
#include "latency_histogram.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <type_traits>
#include <vector>

namespace {

using aquavis::cli::LatencyHistogram;

double nearest_rank(std::vector<double> v, double q) {  // the definition the summary printed before
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(q * double(v.size())))];
}

// No heap: the whole state is the object itself, so its memory is sizeof() whatever was added.
static_assert(std::is_trivially_copyable_v<LatencyHistogram>, "the histogram must own no heap memory");
static_assert(sizeof(LatencyHistogram) < 20 * 1024, "about 2100 counters");

TEST(LatencyHistogram, AMillionAddsKeepTheQuantilesWithinTheStatedError) {
  // Frame times as a run sees them: mostly near 30 ms, a long tail, a few stalls of seconds.
  std::mt19937 random(18);
  std::lognormal_distribution<double> frame(std::log(30.0), 0.4);
  std::uniform_real_distribution<double> stall(500.0, 5000.0);
  std::uniform_int_distribution<int> one_in(0, 999);
  LatencyHistogram h;
  std::vector<double> values;
  values.reserve(1'000'000);
  for (int i = 0; i < 1'000'000; ++i) {
    const double ms = one_in(random) == 0 ? stall(random) : frame(random);
    h.add(ms);
    values.push_back(ms);
  }
  EXPECT_EQ(h.count(), 1'000'000u);
  for (const double q : {0.0, 0.01, 0.5, 0.95, 0.99, 0.999, 1.0}) {
    const double exact = nearest_rank(values, q);
    EXPECT_LE(std::abs(h.quantile(q) - exact), LatencyHistogram::kRelativeError * exact) << "q " << q << ": exact " << exact;
  }
  double sum = 0;
  for (const double v : values) sum += v;
  EXPECT_NEAR(h.mean(), sum / double(values.size()), 1e-9 * sum / double(values.size()));
}

TEST(LatencyHistogram, EdgesAreReportedWithinTheValuesSeen) {
  LatencyHistogram h;
  EXPECT_EQ(h.quantile(0.5), 0.0) << "nothing added";
  h.add(0.0);  // below 1 us: the smallest value seen
  EXPECT_EQ(h.quantile(0.5), 0.0);
  LatencyHistogram one;
  one.add(42.0);
  EXPECT_NEAR(one.quantile(0.99), 42.0, LatencyHistogram::kRelativeError * 42.0);
  EXPECT_GE(one.quantile(0.0), 42.0 * (1 - LatencyHistogram::kRelativeError));
  LatencyHistogram huge;
  huge.add(5e6);  // above 1000 s: the largest value seen
  huge.add(2e7);
  EXPECT_EQ(huge.quantile(1.0), 2e7);
}

}  // namespace
