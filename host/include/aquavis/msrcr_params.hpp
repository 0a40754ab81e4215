// Parameters of multi-scale retinex with colour restoration (MSRCR).
#pragma once
#include <vector>

namespace aquavis {

enum class MsrcrOutput {
  balance,      // simplest colour balance: clip low%/high% of pixels, stretch to 0..255 (IPOL's choice)
  gain_offset,  // out = gain * v + offset, clamped (Jobson et al.'s canonical gain/offset)
};

struct MsrcrParams {
  std::vector<float> sigmas{5.0f, 24.0f, 48.0f};  // the spherical robot's scales at 320x240
  float low_clip_percent = 1.0f;
  float high_clip_percent = 1.0f;
  float alpha = 125.0f;  // colour restoration: CRF_c = ln(alpha * I_c) - ln(sum_k I_k)
  MsrcrOutput output = MsrcrOutput::balance;
  float gain = 32.0f;     // gain_offset mode; keeps a neutral pixel near mid-grey with natural logs
  float offset = 128.0f;
  bool gray = false;      // grey-only MSR (the FPGA core's path): no colour restoration, one channel out
  // When > 0, each sigma is multiplied by width / sigma_reference_width (sigmas given for that width).
  int sigma_reference_width = 0;
  int box_passes = 3;     // extended-box passes per direction approximating each Gaussian

  bool operator==(const MsrcrParams&) const = default;
};

// Throws Error(invalid_argument) naming the offending parameter.
void validate(const MsrcrParams& params);

}  // namespace aquavis
