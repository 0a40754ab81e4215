#include "enhance_options.hpp"

#include "cli_common.hpp"

namespace aquavis::cli {

void EnhanceOptions::add_to(CLI::App& cmd) {
  cmd.add_option("--sigmas", sigmas, "Gaussian scales of the retinex, comma-separated")->capture_default_str();
  cmd.add_option("--balance", balance, "colour balance: percent of pixels saturated low,high")->capture_default_str();
  cmd.add_flag("--gray", gray, "grey-only MSR (no colour restoration; one channel out)");
  cmd.add_option("--output-mode", mode, "balance (simplest colour balance) or gain (gain * v + offset)")
      ->check(CLI::IsMember({"balance", "gain"}))->capture_default_str();
  cmd.add_option("--gain", gain, "gain of --output-mode gain")->capture_default_str();
  cmd.add_option("--offset", offset, "offset of --output-mode gain")->capture_default_str();
  cmd.add_option("--scale-sigmas", scale_width, "scale the sigmas by image width / this width (e.g. 320)")
      ->check(CLI::NonNegativeNumber);
}

MsrcrParams EnhanceOptions::params() const {
  MsrcrParams p;
  p.sigmas = parse_float_list(sigmas, "--sigmas");
  const auto clip = parse_float_list(balance, "--balance");
  if (clip.size() != 2) throw CLI::ValidationError("--balance", "needs two numbers, low,high (e.g. 1,1)");
  p.low_clip_percent = clip[0];
  p.high_clip_percent = clip[1];
  p.gray = gray;
  p.output = mode == "gain" ? MsrcrOutput::gain_offset : MsrcrOutput::balance;
  p.gain = gain;
  p.offset = offset;
  p.sigma_reference_width = scale_width;
  validate(p);
  return p;
}

}  // namespace aquavis::cli
