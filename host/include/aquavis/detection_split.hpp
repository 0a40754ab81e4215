// The fixed split of shared/data/detection into a tuning set and a validation set (issue 16;
// docs/benchmarks.md, "Detection: tuning and validation"), and each sequence's category. Detection
// defaults are chosen on the tuning set alone; the validation set only reports. Made once, by category
// (every kind of scene on both sides), before any score was looked at, and not changed after.
#pragma once
#include <optional>
#include <string>
#include <string_view>

#include "aquavis/tracking_split.hpp"

namespace aquavis::cdnet {

using otb::Split;

// The set a sequence belongs to, by its folder name; nullopt for a sequence outside the split.
std::optional<Split> split_of(std::string_view sequence);
// The scene category: the table's for the shared sequences ("water" for the UCSD clips over water),
// else the CDnet-style prefix before the first '_' ("cameraJitter_x" -> "cameraJitter"), else "other".
std::string category_of(std::string_view sequence);

}  // namespace aquavis::cdnet
