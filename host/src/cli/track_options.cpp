#include "track_options.hpp"

#include "aquavis/error.hpp"

namespace aquavis::cli {

void TrackOptions::add_to(CLI::App& cmd) { add_to(cmd, PipelineParams(), "--learning-rate"); }

void TrackOptions::add_to(CLI::App& cmd, const PipelineParams& defaults, const std::string& learning_rate_flag) {
  keys.add(cmd, "--tracker", "track.tracker", defaults);
  keys.add(cmd, "--kalman", "track.kalman.model", defaults);
  keys.add(cmd, "--features", "track.fct.features", defaults);
  keys.add(cmd, learning_rate_flag, "track.fct.learning_rate", defaults);
  keys.add(cmd, "--search-radius", "track.fct.coarse_radius", defaults);
  keys.add(cmd, "--min-confidence", "track.state.min_confidence", defaults);
  keys.add(cmd, "--max-predicted", "track.state.max_predicted", defaults);
  keys.add(cmd, "--process-noise", "track.kalman.process_noise", defaults);
  keys.add(cmd, "--measurement-noise", "track.kalman.measurement_noise", defaults);
  keys.add(cmd, "--still-step-rate", "track.kalman.still_step_rate", defaults);
  keys.add(cmd, "--seed", "track.fct.seed", defaults);
  keys.add(cmd, "--window-influence", "track.siam.window_influence", defaults);
  keys.add(cmd, "--penalty-k", "track.siam.penalty_k", defaults);
  keys.add(cmd, "--context", "track.siam.context", defaults);
  keys.add(cmd, "--mask-margin", "track.siam.mask_margin", defaults);
  keys.add(cmd, "--size-rate", "track.siam.size_rate", defaults);
  keys.add(cmd, "--refresh-rate", "track.siam.refresh_rate", defaults);
  keys.add(cmd, "--refresh-interval", "track.siam.refresh_interval", defaults);
  keys.add(cmd, "--min-score", "track.siam.min_score", defaults);
  keys.add(cmd, "--backbone", "track.siam.backbone_onnx", defaults);
  keys.add(cmd, "--model", "track.nano.model", defaults);
  keys.add(cmd, "--engine", "track.nano.engine", defaults);
}

PipelineParams TrackOptions::resolved() const {
  PipelineParams p;
  keys.apply(p);
  validate(p.track);
  if (p.tracker == TrackerKind::siam) validate(effective_siam(p));
  if (p.tracker == TrackerKind::nano) validate(effective_nano(p));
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
  // The nano tracker has no motion model (its procedure searches around the last centre).
  if (p.tracker == TrackerKind::nano) return name;
  return model == KalmanModel::off ? name : name + "+kalman(" + config_value(p, "track.kalman.model") + ")";
}

}  // namespace aquavis::cli
