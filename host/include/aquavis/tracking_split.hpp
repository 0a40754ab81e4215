// The fixed split of shared/data/tracking into a tuning set and a validation set (issue 15;
// docs/benchmarks.md, "Tuning and validation"). Every default is chosen on the tuning set alone; the
// validation set only reports. The split is made once and is not changed after seeing a result.
#pragma once
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace aquavis::otb {

enum class Split { all, tuning, validation };

std::optional<Split> parse_split(std::string_view name);  // "all", "tuning", "validation"
const char* to_string(Split split);

// The set a sequence belongs to, by its folder name (exact, as shared/data/tracking spells it);
// nullopt for a sequence outside the split (one of the user's own).
std::optional<Split> split_of(std::string_view sequence);
// The sequence names of a set, in the order docs/benchmarks.md lists them (all: tuning then validation).
std::vector<std::string> split_sequences(Split split);

// The spread of per-sequence values (AUCs): each sequence weighs the same; the population standard
// deviation (n, not n - 1: these are all the sequences of the set, not a sample of them).
struct Spread {
  std::size_t n = 0;
  double mean = 0, min = 0, max = 0, stddev = 0;
};
Spread spread(const std::vector<double>& values);  // all zero for no values

}  // namespace aquavis::otb
