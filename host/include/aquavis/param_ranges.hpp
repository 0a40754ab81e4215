// The range and meaning of every configuration key, in one table (param_ranges.cpp) below the YAML layer:
// validate() checks the parameter structs against these ranges, the key table of config.cpp reads its
// ranges and help from here, and the command line's options take their help from the key table.
// Constraints between two fields (low + high clip < 100, min_rects <= max_rects) stay in validate().
// Every stage checks a single field with check_param_range() (types.cpp through its Checks helper).
#pragma once
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace aquavis {

// The values a number may take: an interval, each end open or closed, either end unbounded.
struct ParamRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  bool contains(double v) const { return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi); }  // false for NaN
  std::string text() const;         // "> 0", "[3, 5]", "any finite number"
  std::string requirement() const;  // what follows "must be": "in [3, 5]", "> 0"
  // "9 is out of range (must be in [3, 5])"
  std::string violated_by(const std::string& value) const { return value + " is out of range (must be " + requirement() + ")"; }
};

// One configuration key (a dotted path) or section of keys.
struct ParamSpec {
  std::string path;                 // "detect.background.components"
  std::string help;                 // meaning and units
  std::optional<ParamRange> range;  // a number's range (of each value, for a list); none for other keys
  std::size_t max_items = 0;        // a list key takes 1 to this many numbers; 0: one value
  std::string values;               // a text key: what it takes ("a file path or \"\"")
};

// Every key and section. Which are keys of which type, and their order in the dump, is config.cpp's table.
const std::vector<ParamSpec>& param_specs();
// The spec of `path`; throws std::logic_error for a path that is not in the table (a typo in the code).
const ParamSpec& param_spec(std::string_view path);
// The range of the number key `path`; throws std::logic_error when it has none.
const ParamRange& param_range(std::string_view path);

// validate()'s check of one field against its key's range: throws Error(invalid_argument)
// "STAGE: NAME must be REQUIREMENT" followed by `note` (", got 5") when `value` is outside it.
void check_param_range(std::string_view stage, double value, std::string_view key, std::string_view name,
                       std::string_view note = {});

}  // namespace aquavis
