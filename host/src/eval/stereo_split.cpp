#include "aquavis/stereo_split.hpp"

namespace aquavis::middlebury {
namespace {

struct Entry {
  const char* name;
  Split set;
};
// 2001/tsukuba and 2001/venus are the v2 scenes without their masks: on the same side as those.
constexpr Entry kSplit[] = {
    {"2001/barn1", Split::tuning},        {"2001/barn2", Split::validation},     {"2001/bull", Split::tuning},
    {"2001/map", Split::validation},      {"2001/poster", Split::tuning},        {"2001/sawtooth", Split::validation},
    {"2001/tsukuba", Split::tuning},      {"2001/venus", Split::validation},     {"v2/tsukuba", Split::tuning},
    {"v2/venus", Split::validation},      {"2006/Aloe", Split::tuning},          {"2006/Baby1", Split::validation},
    {"2006/Baby2", Split::tuning},        {"2006/Baby3", Split::validation},     {"2006/Bowling1", Split::tuning},
    {"2006/Cloth1", Split::validation},   {"2006/Cloth2", Split::tuning},        {"2006/Flowerpots", Split::validation},
    {"2006/Lampshade1", Split::tuning},   {"2006/Midd1", Split::validation},     {"2006/Monopoly", Split::tuning},
    {"2006/Plastic", Split::validation},  {"2006/Rocks1", Split::tuning},        {"2006/Wood1", Split::validation},
    {"2005/Art", Split::tuning},          {"2005/Books", Split::validation},     {"2014/Adirondack", Split::validation},
};

}  // namespace

std::optional<Split> split_of(std::string_view scene) {
  for (const Entry& e : kSplit)
    if (scene == e.name) return e.set;
  return std::nullopt;
}

}  // namespace aquavis::middlebury
