// The tracker options shared by `track` and `eval track`.
#pragma once
#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "aquavis/tracker.hpp"

namespace aquavis::cli {

struct TrackOptions {
  std::string tracker = "fct";
  std::string kalman = "cv";
  FctParams fct;
  void add_to(CLI::App& cmd);
  FctParams resolved() const;  // throws Error(invalid_argument) naming the parameter
  std::unique_ptr<Tracker> make(Device& device) const;
};

KalmanModel parse_kalman(const std::string& name);  // "ca", "cv" or "off"

}  // namespace aquavis::cli
