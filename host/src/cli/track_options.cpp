#include "track_options.hpp"

#include "aquavis/error.hpp"

namespace aquavis::cli {

void TrackOptions::add_to(CLI::App& cmd) { add_to(cmd, PipelineParams(), "--learning-rate"); }

void TrackOptions::add_to(CLI::App& cmd, const PipelineParams& defaults, const std::string& learning_rate_flag) {
  keys.add(cmd, "--tracker", "track.tracker", "the tracker", defaults);
  keys.add(cmd, "--kalman", "track.kalman.model", "motion prediction: imm (constant velocity or holding still, whichever fits), cv (constant velocity), ca (constant acceleration) or off",
           defaults);
  keys.add(cmd, "--features", "track.fct.features", "FCT: random Haar-like features", defaults);
  keys.add(cmd, learning_rate_flag, "track.fct.learning_rate", "FCT: lambda, weight of the old classifier", defaults);
  keys.add(cmd, "--search-radius", "track.fct.coarse_radius", "FCT: coarse search radius (px, step 4)", defaults);
  keys.add(cmd, "--min-confidence", "track.state.min_confidence", "below this confidence (score / typical score) a frame is predicted",
           defaults);
  keys.add(cmd, "--max-predicted", "track.state.max_predicted", "predicted frames in a row before the target is lost", defaults);
  keys.add(cmd, "--process-noise", "track.kalman.process_noise", "Kalman q", defaults);
  keys.add(cmd, "--measurement-noise", "track.kalman.measurement_noise", "Kalman r (px^2)", defaults);
  keys.add(cmd, "--still-step-rate", "track.kalman.still_step_rate", "imm: the still model's step follows the measured steps (0: r)", defaults);
  keys.add(cmd, "--seed", "track.fct.seed", "FCT: seed of the measurement matrix and the sampling", defaults);
  keys.add(cmd, "--window-influence", "track.siam.window_influence", "siam: weight of the cosine window", defaults);
  keys.add(cmd, "--penalty-k", "track.siam.penalty_k", "siam: scale/aspect change penalty", defaults);
  keys.add(cmd, "--context", "track.siam.context", "siam: exemplar context p = context (w + h)", defaults);
  keys.add(cmd, "--mask-margin", "track.siam.mask_margin", "siam: cells of context the kernels see around the target", defaults);
  keys.add(cmd, "--size-rate", "track.siam.size_rate", "siam: size smoothing rate", defaults);
  keys.add(cmd, "--refresh-rate", "track.siam.refresh_rate", "siam: template update weight on confident frames (0: never)", defaults);
  keys.add(cmd, "--refresh-interval", "track.siam.refresh_interval", "siam: frames between template refreshes (at most)", defaults);
  keys.add(cmd, "--min-score", "track.siam.min_score", "siam: below this class score a frame is predicted", defaults);
  keys.add(cmd, "--backbone", "track.siam.backbone_onnx",
           "siam: ONNX backbone (trained weights) run by OpenCV DNN instead of the hand-made features", defaults);
}

PipelineParams TrackOptions::resolved() const {
  PipelineParams p;
  keys.apply(p);
  validate(p.track);
  if (p.tracker == TrackerKind::siam) validate(effective_siam(p));
  return p;
}

std::unique_ptr<Tracker> TrackOptions::make(Device& device, std::optional<KalmanModel> model, std::optional<std::uint32_t> seed) const {
  PipelineParams p = resolved();
  if (model) p.track.kalman = *model;
  if (seed) p.track.seed = *seed;
  return make_tracker(device, p);
}

std::string TrackOptions::label(KalmanModel model) const {
  PipelineParams p = resolved();
  p.track.kalman = model;
  const std::string name = "aquavis " + config_value(p, "track.tracker");
  return model == KalmanModel::off ? name : name + "+kalman(" + config_value(p, "track.kalman.model") + ")";
}

}  // namespace aquavis::cli
