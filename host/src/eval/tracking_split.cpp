#include "aquavis/tracking_split.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace aquavis::otb {
namespace {

// The one place the split is written (docs/benchmarks.md gives the reasons). Tuning: the five sequences
// every earlier default was chosen on, and one drone sequence over land. Validation: the three new OTB
// sequences and the two drone sequences over water.
struct Entry {
  const char* name;
  Split set;
};
constexpr Entry kSplit[] = {
    {"Crossing", Split::tuning},     {"Dog1", Split::tuning},         {"Jogging-1", Split::tuning},
    {"DragonBaby", Split::tuning},   {"bag", Split::tuning},          {"MountainBike6", Split::tuning},
    {"Girl", Split::validation},     {"Deer", Split::validation},     {"Surfer", Split::validation},
    {"Surfing06", Split::validation}, {"wakeboard7", Split::validation},
};

}  // namespace

std::optional<Split> parse_split(std::string_view name) {
  if (name == "all") return Split::all;
  if (name == "tuning") return Split::tuning;
  if (name == "validation") return Split::validation;
  return std::nullopt;
}

const char* to_string(Split split) {
  switch (split) {
    case Split::all: return "all";
    case Split::tuning: return "tuning";
    case Split::validation: return "validation";
  }
  return "?";
}

std::optional<Split> split_of(std::string_view sequence) {
  for (const Entry& e : kSplit)
    if (sequence == e.name) return e.set;
  return std::nullopt;
}

std::vector<std::string> split_sequences(Split split) {
  std::vector<std::string> names;
  for (const Entry& e : kSplit)
    if (split == Split::all || e.set == split) names.emplace_back(e.name);
  return names;
}

Spread spread(const std::vector<double>& values) {
  Spread s;
  s.n = values.size();
  if (values.empty()) return s;
  s.mean = std::accumulate(values.begin(), values.end(), 0.0) / double(s.n);
  s.min = *std::min_element(values.begin(), values.end());
  s.max = *std::max_element(values.begin(), values.end());
  double ss = 0;
  for (double v : values) ss += (v - s.mean) * (v - s.mean);
  s.stddev = std::sqrt(ss / double(s.n));
  return s;
}

}  // namespace aquavis::otb
