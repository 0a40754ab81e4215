// The stage table (see stages.hpp).
#include "stages.hpp"

#include <array>

#include "anchor_msrcr.hpp"

namespace aquavis::bench {
namespace {
const std::array<StageEntry, 4> kStages{{
    {"enhance", kAnchorMsrcrName, &run_enhance},  // MSRCR colour enhancement
    {"gmm", "opencv_bgsegm_mog", &run_gmm},       // Gaussian-mixture update alone, K = 4, grey and colour
    {"detect", "opencv_bgsegm_mog", &run_detect}, // + opening + connected regions, grey and colour
    {"track", "opencv_mil", &run_track},          // one FCT frame (search + training), grey
}};
}  // namespace

std::span<const StageEntry> stage_table() { return kStages; }

const StageEntry* find_stage(std::string_view name) {
  for (const auto& s : kStages)
    if (s.name == name) return &s;
  return nullptr;
}

}  // namespace aquavis::bench
