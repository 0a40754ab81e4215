#include "detect_options.hpp"

#include "aquavis/error.hpp"
#include "aquavis/io.hpp"

namespace aquavis::cli {

PipelineParams DetectOptions::standalone_defaults() {
  PipelineParams p;
  p.detect = DetectorParams{};
  return p;
}

void DetectOptions::add_to(CLI::App& cmd, const PipelineParams& defaults, const std::string& learning_rate_flag) {
  keys.add(cmd, "--method", "detect.background.method", defaults);
  keys.add(cmd, "--components", "detect.background.components", defaults);
  keys.add(cmd, learning_rate_flag, "detect.background.learning_rate", defaults);
  keys.add(cmd, "--history", "detect.background.history", defaults);
  keys.add(cmd, "--background-ratio", "detect.background.background_ratio", defaults);
  keys.add_switch(cmd, "--shadows", "detect.background.shadows", "true");
  keys.add(cmd, "--shadow-tau", "detect.background.shadow_tau", defaults);
  keys.add(cmd, "--shadow-label", "detect.background.shadow_label", defaults);
  keys.add(cmd, "--morphology", "detect.regions.morphology", defaults);
  keys.add(cmd, "--min-area", "detect.regions.min_area", defaults);
  keys.add_switch(cmd, "--mask-min-area", "detect.regions.mask_min_area", "true");
  keys.add(cmd, "--target", "detect.target", defaults);
  keys.add(cmd, "--downscale", "detect.downscale", defaults);
  keys.add(cmd, "--global-change", "detect.global_change_fraction", defaults);
  cmd.add_option("--roi", roi_file, "mask image: nonzero = region of interest (CDnet ROI.bmp works)");
}

void DetectOptions::apply_roi(Detector& detector) const {
  if (!roi_file.empty()) detector.set_roi(io::read_mask(roi_file).view());
}

void DetectOptions::apply_roi(Pipeline& pipeline) const {
  if (!roi_file.empty()) pipeline.set_roi(io::read_mask(roi_file).view());
}

DetectorParams DetectOptions::resolved() const {
  PipelineParams p = standalone_defaults();
  keys.apply(p);
  validate(p.detect);
  return p.detect;
}

}  // namespace aquavis::cli
