// The MSRCR options shared by `enhance` and `run`; each sets a key of enhance.msrcr (key_options.hpp).
#pragma once
#include <CLI/CLI.hpp>

#include "aquavis/msrcr_params.hpp"
#include "key_options.hpp"

namespace aquavis::cli {

struct EnhanceOptions {
  KeyOptions keys;
  void add_to(CLI::App& cmd);  // defaults: PipelineParams()
  void add_to(CLI::App& cmd, const PipelineParams& defaults);
  void apply(PipelineParams& params) const { keys.apply(params); }
  MsrcrParams params() const;  // the defaults with the given options; throws Error(invalid_argument) naming the option
};

}  // namespace aquavis::cli
