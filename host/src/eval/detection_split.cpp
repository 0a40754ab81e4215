#include "aquavis/detection_split.hpp"

namespace aquavis::cdnet {
namespace {

// Each category is split in two (alternating in name order where it has several sequences); the water
// clips two and two. highway_dev is on the tuning side: every earlier detection default was chosen on it.
struct Entry {
  const char* name;
  const char* category;
  Split set;
};
constexpr Entry kSplit[] = {
    {"highway_dev", "baseline", Split::tuning},
    {"cameraJitter_traffic", "cameraJitter", Split::tuning},
    {"dynamicBackground_fall", "dynamicBackground", Split::validation},
    {"sbi2015_Foliage", "sbi2015", Split::tuning},
    {"sbi2015_IBMtest2", "sbi2015", Split::validation},
    {"ucsd_birds", "water", Split::tuning},
    {"ucsd_boats", "water", Split::tuning},
    {"ucsd_bottle", "water", Split::validation},
    {"ucsd_flock", "water", Split::validation},
    {"ucsd_chopper", "ucsd", Split::tuning},
    {"ucsd_cyclists", "ucsd", Split::validation},
    {"ucsd_freeway", "ucsd", Split::tuning},
    {"ucsd_hockey", "ucsd", Split::validation},
    {"ucsd_jump", "ucsd", Split::tuning},
    {"ucsd_landing", "ucsd", Split::validation},
    {"ucsd_peds", "ucsd", Split::tuning},
    {"ucsd_rain", "ucsd", Split::validation},
    {"ucsd_skiing", "ucsd", Split::tuning},
    {"ucsd_traffic", "ucsd", Split::validation},
};

const Entry* find(std::string_view sequence) {
  for (const Entry& e : kSplit)
    if (sequence == e.name) return &e;
  return nullptr;
}

}  // namespace

std::optional<Split> split_of(std::string_view sequence) {
  if (const Entry* e = find(sequence)) return e->set;
  return std::nullopt;
}

std::string category_of(std::string_view sequence) {
  if (const Entry* e = find(sequence)) return e->category;
  const auto cut = sequence.find('_');
  return cut == std::string_view::npos || cut == 0 ? "other" : std::string(sequence.substr(0, cut));
}

}  // namespace aquavis::cdnet
