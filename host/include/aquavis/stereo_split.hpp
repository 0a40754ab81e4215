// The fixed split of shared/data/stereo's 25 scored Middlebury scenes into a tuning set (12) and a
// validation set (13) (issue 17; docs/benchmarks.md, "Stereo: tuning and validation"). Matcher defaults
// are chosen on the tuning set alone; the validation set only reports. Made once, before any score was
// looked at: alternating in name order inside each collection, so every collection is on both sides,
// and the one 2014 scene (the largest, most recent kind) left for validation.
#pragma once
#include <optional>
#include <string_view>

#include "aquavis/tracking_split.hpp"

namespace aquavis::middlebury {

using otb::Split;

// The set of a scene by its Scene::name ("2006/Aloe"); nullopt for a scene outside the split.
std::optional<Split> split_of(std::string_view scene);

}  // namespace aquavis::middlebury
