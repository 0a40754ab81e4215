// The detector options shared by `detect` and `eval detect`.
#pragma once
#include <CLI/CLI.hpp>

#include "aquavis/detector.hpp"

namespace aquavis::cli {

struct DetectOptions {
  std::string method = "gmm";
  DetectorParams params;
  void add_to(CLI::App& cmd);
  DetectorParams resolved() const;  // throws Error(invalid_argument) naming the parameter
};

}  // namespace aquavis::cli
