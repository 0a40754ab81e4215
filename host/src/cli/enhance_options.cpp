#include "enhance_options.hpp"

namespace aquavis::cli {

void EnhanceOptions::add_to(CLI::App& cmd) { add_to(cmd, PipelineParams()); }

void EnhanceOptions::add_to(CLI::App& cmd, const PipelineParams& defaults) {
  keys.add(cmd, "--sigmas", "enhance.msrcr.sigmas", "Gaussian scales of the retinex, comma-separated", defaults);
  keys.add_split(cmd, "--balance", {"enhance.msrcr.low_clip_percent", "enhance.msrcr.high_clip_percent"},
                 "colour balance: percent of pixels saturated low,high", defaults);
  keys.add_switch(cmd, "--gray", "enhance.msrcr.gray", "true", "grey-only MSR (no colour restoration; one channel out)");
  keys.add(cmd, "--output-mode", "enhance.msrcr.output", "balance (simplest colour balance) or gain (gain * v + offset)", defaults);
  keys.add(cmd, "--gain", "enhance.msrcr.gain", "gain of --output-mode gain", defaults);
  keys.add(cmd, "--offset", "enhance.msrcr.offset", "offset of --output-mode gain", defaults);
  keys.add(cmd, "--scale-sigmas", "enhance.msrcr.sigma_reference_width", "scale the sigmas by image width / this width (e.g. 320)",
           defaults);
}

MsrcrParams EnhanceOptions::params() const {
  PipelineParams p;
  keys.apply(p);
  validate(p.msrcr);
  return p.msrcr;
}

}  // namespace aquavis::cli
