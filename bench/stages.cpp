// The stage table (see stages.hpp): one line per stage, in the order `--stages all` runs them.
#include "stages.hpp"

#include <vector>

namespace aquavis::bench {

// Each defined in its stage_<name>.cpp.
StageEntry enhance_stage();   // MSRCR colour enhancement
StageEntry gmm_stage();       // Gaussian-mixture update alone, K = 4, grey and colour
StageEntry detect_stage();    // + opening + connected regions, grey and colour
StageEntry track_stage();     // one FCT frame (search + training), grey
StageEntry xcorr_stage();     // the Siamese trackers' cross-correlation: depthwise and up-channel shapes
StageEntry pipeline_stage();  // aquavis::Pipeline end to end: enhance + detect, enhance + track
StageEntry stereo_stage();    // semi-global matching of one pair, 450x375 / 64 and 640x480 / 128 disparities

std::span<const StageEntry> stage_table() {
  static const std::vector<StageEntry> stages{enhance_stage(), gmm_stage(), detect_stage(), track_stage(),
                                              xcorr_stage(), pipeline_stage(), stereo_stage()};
  return stages;
}

const StageEntry* find_stage(std::string_view name) {
  for (const auto& s : stage_table())
    if (s.name == name) return &s;
  return nullptr;
}

}  // namespace aquavis::bench
