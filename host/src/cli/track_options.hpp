// The tracker options shared by `track` and `eval track`.
#pragma once
#include <CLI/CLI.hpp>
#include <memory>
#include <optional>
#include <string>

#include "aquavis/tracker.hpp"

namespace aquavis::cli {

struct TrackOptions {
  std::string tracker = "fct";
  std::string kalman = "cv";
  FctParams fct;
  SiamParams siam;
  void add_to(CLI::App& cmd);
  // Throw Error(invalid_argument) naming the parameter.
  FctParams resolved() const;
  SiamParams resolved_siam() const;
  void check() const;  // the chosen tracker's parameters
  // The chosen tracker, with `model` in place of --kalman when given.
  std::unique_ptr<Tracker> make(Device& device, std::optional<KalmanModel> model = std::nullopt) const;
  std::string label(KalmanModel model) const;  // "aquavis fct+kalman(cv)", "aquavis siam", ...
};

KalmanModel parse_kalman(const std::string& name);  // "ca", "cv" or "off"

}  // namespace aquavis::cli
