#include "detect_options.hpp"

#include "aquavis/error.hpp"
#include "aquavis/io.hpp"

namespace aquavis::cli {

void DetectOptions::add_to(CLI::App& cmd) {
  auto& bg = params.background;
  cmd.add_option("--method", method, "gmm (Gaussian mixture, KaewTraKulPong-Bowden) or gbm (one Gaussian)")
      ->check(CLI::IsMember({"gmm", "gbm"}))->capture_default_str();
  cmd.add_option("--components", bg.components, "GMM components per pixel (3-5)")->capture_default_str();
  cmd.add_option("--learning-rate", bg.learning_rate, "< 0: 1/min(n, history); 0: frozen model; > 0: fixed")->capture_default_str();
  cmd.add_option("--history", bg.history, "frames of the warm-start learning rate")->capture_default_str();
  cmd.add_option("--background-ratio", bg.background_ratio, "T: weight share that is background")->capture_default_str();
  cmd.add_option("--morphology", params.regions.morphology, "3x3 passes in order: e = erode, d = dilate (\"\" = none)")
      ->capture_default_str();
  cmd.add_option("--min-area", params.regions.min_area, "drop regions smaller than this many pixels (at full resolution)")
      ->capture_default_str();
  cmd.add_option("--target", target, "target rule: largest, nearest-center or nearest-previous")
      ->check(CLI::IsMember({"largest", "nearest-center", "nearest-previous"}))->capture_default_str();
  cmd.add_option("--downscale", params.downscale, "detect on the frame reduced by this integer factor (idle mode)")
      ->capture_default_str();
  cmd.add_option("--global-change", params.global_change_fraction,
                 "foreground share above which a frame is a global change (re-learn); 1 = off")->capture_default_str();
  cmd.add_option("--roi", roi_file, "mask image: nonzero = region of interest (CDnet ROI.bmp works)");
}

void DetectOptions::apply_roi(Detector& detector) const {
  if (!roi_file.empty()) detector.set_roi(io::read_mask(roi_file).view());
}

DetectorParams DetectOptions::resolved() const {
  DetectorParams p = params;
  p.background.method = method == "gbm" ? BackgroundMethod::gbm : BackgroundMethod::gmm;
  p.target = target == "nearest-center" ? TargetRule::nearest_center
             : target == "nearest-previous" ? TargetRule::nearest_previous : TargetRule::largest;
  validate(p);
  return p;
}

}  // namespace aquavis::cli
