// The detector options shared by `detect`, `eval detect` and `run`; each sets a key of detect.* (key_options.hpp).
#pragma once
#include <CLI/CLI.hpp>

#include "aquavis/detector.hpp"
#include "aquavis/pipeline.hpp"
#include "key_options.hpp"

namespace aquavis::cli {

struct DetectOptions {
  std::string roi_file;  // empty: the whole frame
  KeyOptions keys;
  // `learning_rate_flag` names the background model's learning-rate option (run has two learning rates).
  void add_to(CLI::App& cmd, const PipelineParams& defaults, const std::string& learning_rate_flag = "--learning-rate");
  void apply(PipelineParams& params) const { keys.apply(params); }
  // DetectorParams{} (full resolution: detect's defaults) with the given options, validated; throws
  // Error(invalid_argument) naming the option.
  DetectorParams resolved() const;
  // Reads --roi (when given) into the detector or pipeline; throws Error(io) naming the file.
  void apply_roi(Detector& detector) const;
  void apply_roi(Pipeline& pipeline) const;
  static PipelineParams standalone_defaults();  // PipelineParams with detect = DetectorParams{}
};

}  // namespace aquavis::cli
