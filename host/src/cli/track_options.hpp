// The tracker options shared by `track`, `eval track` and `run`; each sets a key of track.* (key_options.hpp).
#pragma once
#include <CLI/CLI.hpp>
#include <memory>
#include <optional>
#include <string>

#include "aquavis/pipeline.hpp"
#include "aquavis/tracker.hpp"
#include "key_options.hpp"

namespace aquavis::cli {

struct TrackOptions {
  KeyOptions keys;
  // `learning_rate_flag` names FCT's learning-rate option (run has two learning rates).
  void add_to(CLI::App& cmd);  // defaults: PipelineParams(); --learning-rate
  void add_to(CLI::App& cmd, const PipelineParams& defaults, const std::string& learning_rate_flag);
  void apply(PipelineParams& params) const { keys.apply(params); }
  // The defaults with the given options, the tracker's parameters validated; throws
  // Error(invalid_argument) naming the option.
  PipelineParams resolved() const;
  void check() const { (void)resolved(); }
  // The chosen tracker, with `model` in place of --kalman and `seed` in place of --seed when given.
  std::unique_ptr<Tracker> make(Device& device, std::optional<KalmanModel> model = std::nullopt,
                                std::optional<std::uint32_t> seed = std::nullopt) const;
  std::string label(KalmanModel model) const;  // "aquavis fct+kalman(imm)", "aquavis fct", ...
};

}  // namespace aquavis::cli
