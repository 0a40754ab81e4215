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
  cmd.add_option("--tracker", tracker, "fct (fast compressive tracker)")->check(CLI::IsMember({"fct"}))->capture_default_str();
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
}

FctParams TrackOptions::resolved() const {
  FctParams p = fct;
  p.kalman = parse_kalman(kalman);
  validate(p);
  return p;
}

std::unique_ptr<Tracker> TrackOptions::make(Device& device) const { return make_fct_tracker(device, resolved()); }

}  // namespace aquavis::cli
