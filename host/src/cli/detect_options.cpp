#include "detect_options.hpp"

#include "aquavis/error.hpp"

namespace aquavis::cli {

void DetectOptions::add_to(CLI::App& cmd) {
  auto& bg = params.background;
  cmd.add_option("--method", method, "gmm (Gaussian mixture, KaewTraKulPong-Bowden) or gbm (one Gaussian)")
      ->check(CLI::IsMember({"gmm", "gbm"}))->capture_default_str();
  cmd.add_option("--components", bg.components, "GMM components per pixel (3-5)")->capture_default_str();
  cmd.add_option("--learning-rate", bg.learning_rate, "< 0: 1/min(n, history); 0: frozen model; > 0: fixed")->capture_default_str();
  cmd.add_option("--history", bg.history, "frames of the warm-start learning rate")->capture_default_str();
  cmd.add_option("--background-ratio", bg.background_ratio, "T: weight share that is background")->capture_default_str();
  cmd.add_option("--min-area", params.min_area, "drop regions smaller than this many pixels")->capture_default_str();
}

DetectorParams DetectOptions::resolved() const {
  DetectorParams p = params;
  p.background.method = method == "gbm" ? BackgroundMethod::gbm : BackgroundMethod::gmm;
  validate(p.background);
  if (p.min_area < 1) throw Error(ErrorKind::invalid_argument, "--min-area must be >= 1");
  return p;
}

}  // namespace aquavis::cli
