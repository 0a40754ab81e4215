// The detector options shared by `detect` and `eval detect`.
#pragma once
#include <CLI/CLI.hpp>

#include "aquavis/detector.hpp"

namespace aquavis::cli {

struct DetectOptions {
  std::string method = "gmm";
  std::string target = "largest";
  std::string roi_file;  // empty: the whole frame
  DetectorParams params;
  void add_to(CLI::App& cmd);
  DetectorParams resolved() const;  // throws Error(invalid_argument) naming the parameter
  // Reads --roi (when given) into `detector`; throws Error(io) naming the file.
  void apply_roi(Detector& detector) const;
};

}  // namespace aquavis::cli
