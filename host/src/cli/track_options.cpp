#include "track_options.hpp"

#include "aquavis/error.hpp"

namespace aquavis::cli {

KalmanModel parse_kalman(const std::string& name) {
  if (name == "ca") return KalmanModel::constant_acceleration;
  if (name == "cv") return KalmanModel::constant_velocity;
  if (name == "off") return KalmanModel::off;
  throw Error(ErrorKind::invalid_argument, "--kalman must be ca, cv or off, got '" + name + "'");
}

void TrackOptions::add_to(CLI::App& cmd) {
  cmd.add_option("--tracker", tracker, "fct (fast compressive tracker) or siam (SiamRPN-style, hand-made features)")
      ->check(CLI::IsMember({"fct", "siam"}))->capture_default_str();
  cmd.add_option("--kalman", kalman, "motion prediction: ca (constant acceleration), cv (constant velocity) or off")
      ->check(CLI::IsMember({"ca", "cv", "off"}))->capture_default_str();
  cmd.add_option("--features", fct.features, "FCT: random Haar-like features")->capture_default_str();
  cmd.add_option("--learning-rate", fct.learning_rate, "FCT: lambda, weight of the old classifier")->capture_default_str();
  cmd.add_option("--search-radius", fct.coarse_radius, "FCT: coarse search radius (px, step 4)")->capture_default_str();
  cmd.add_option("--min-confidence", fct.min_confidence, "below this confidence (score / typical score) a frame is predicted")
      ->capture_default_str();
  cmd.add_option("--max-predicted", fct.max_predicted, "predicted frames in a row before the target is lost")->capture_default_str();
  cmd.add_option("--process-noise", fct.process_noise, "Kalman q")->capture_default_str();
  cmd.add_option("--measurement-noise", fct.measurement_noise, "Kalman r (px^2)")->capture_default_str();
  cmd.add_option("--seed", fct.seed, "FCT: seed of the measurement matrix and the sampling")->capture_default_str();
  cmd.add_option("--window-influence", siam.window_influence, "siam: weight of the cosine window")->capture_default_str();
  cmd.add_option("--penalty-k", siam.penalty_k, "siam: scale/aspect change penalty")->capture_default_str();
  cmd.add_option("--context", siam.context, "siam: exemplar context p = context (w + h)")->capture_default_str();
  cmd.add_option("--mask-margin", siam.mask_margin, "siam: cells of context the kernels see around the target")->capture_default_str();
  cmd.add_option("--size-rate", siam.size_rate, "siam: size smoothing rate")->capture_default_str();
  cmd.add_option("--refresh-rate", siam.refresh_rate, "siam: template update weight on confident frames (0: never)")
      ->capture_default_str();
  cmd.add_option("--refresh-interval", siam.refresh_interval, "siam: frames between template refreshes (at most)")->capture_default_str();
  cmd.add_option("--min-score", siam.min_score, "siam: below this class score a frame is predicted")->capture_default_str();
  cmd.add_option("--backbone", siam.backbone_onnx, "siam: ONNX backbone (trained weights) run by OpenCV DNN instead of the hand-made features");
}

FctParams TrackOptions::resolved() const {
  FctParams p = fct;
  p.kalman = parse_kalman(kalman);
  validate(p);
  return p;
}

SiamParams TrackOptions::resolved_siam() const {
  SiamParams p = siam;
  p.kalman = parse_kalman(kalman);
  p.max_predicted = fct.max_predicted;
  p.process_noise = fct.process_noise;
  p.measurement_noise = fct.measurement_noise;
  validate(p);
  return p;
}

void TrackOptions::check() const {
  if (tracker == "siam") (void)resolved_siam();
  else (void)resolved();
}

std::unique_ptr<Tracker> TrackOptions::make(Device& device, std::optional<KalmanModel> model) const {
  if (tracker == "siam") {
    SiamParams p = resolved_siam();
    if (model) p.kalman = *model;
    return make_siam_tracker(device, p);
  }
  FctParams p = resolved();
  if (model) p.kalman = *model;
  return make_fct_tracker(device, p);
}

std::string TrackOptions::label(KalmanModel model) const {
  switch (model) {
    case KalmanModel::off: return "aquavis " + tracker;
    case KalmanModel::constant_velocity: return "aquavis " + tracker + "+kalman(cv)";
    case KalmanModel::constant_acceleration: return "aquavis " + tracker + "+kalman(ca)";
  }
  return "aquavis " + tracker;
}

}  // namespace aquavis::cli
