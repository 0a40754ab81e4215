// The MSRCR options shared by `enhance` and `run`.
#pragma once
#include <CLI/CLI.hpp>

#include "aquavis/msrcr_params.hpp"

namespace aquavis::cli {

struct EnhanceOptions {
  std::string sigmas = "5,24,48";
  std::string balance = "1,1";
  bool gray = false;
  std::string mode = "balance";
  float gain = MsrcrParams{}.gain;
  float offset = MsrcrParams{}.offset;
  int scale_width = 0;
  void add_to(CLI::App& cmd);
  MsrcrParams params() const;  // throws CLI::ValidationError naming the option
};

}  // namespace aquavis::cli
