#include "enhance_options.hpp"

namespace aquavis::cli {

void EnhanceOptions::add_to(CLI::App& cmd) { add_to(cmd, PipelineParams()); }

void EnhanceOptions::add_to(CLI::App& cmd, const PipelineParams& defaults) {
  keys.add(cmd, "--sigmas", "enhance.msrcr.sigmas", defaults);
  keys.add_split(cmd, "--balance", {"enhance.msrcr.low_clip_percent", "enhance.msrcr.high_clip_percent"},
                 "colour balance: percent of pixels saturated low,high", defaults);
  keys.add_switch(cmd, "--gray", "enhance.msrcr.gray", "true");
  keys.add(cmd, "--output-mode", "enhance.msrcr.output", defaults);
  keys.add(cmd, "--gain", "enhance.msrcr.gain", defaults);
  keys.add(cmd, "--offset", "enhance.msrcr.offset", defaults);
  keys.add(cmd, "--scale-sigmas", "enhance.msrcr.sigma_reference_width", defaults);
}

MsrcrParams EnhanceOptions::params() const {
  PipelineParams p;
  keys.apply(p);
  validate(p.msrcr);
  return p.msrcr;
}

}  // namespace aquavis::cli
