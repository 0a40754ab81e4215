// The per-pixel steps of the MSRCR reference, inline so that the CPU backend's loops over whole rows
// inline and vectorise them (as out-of-line calls across translation units they were ~12% of the
// 320x240 CPU MSRCR). The arithmetic is the specification; every backend repeats it exactly.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "msrcr_constants.h"

namespace aquavis::reference {

// Grey of a B,G,R pixel: (29 B + 150 G + 77 R + 128) >> 8.
inline std::uint8_t gray_of_bgr(std::uint8_t b, std::uint8_t g, std::uint8_t r) {
  return std::uint8_t((29u * b + 150u * g + 77u * r + 128u) >> 8);
}

// Histogram bin of a retinex value: floor(v * 1024 + 32768) clamped to [0, 65535].
inline std::uint32_t balance_bin(float v) {
  const float scaled = std::floor(v * AQV_MSRCR_HIST_SCALE + AQV_MSRCR_HIST_OFFSET);
  if (!(scaled >= 0.0f)) return 0;  // also NaN
  if (scaled >= float(AQV_MSRCR_HIST_BINS - 1)) return AQV_MSRCR_HIST_BINS - 1;
  return std::uint32_t(scaled);
}

// Output level of bin q: (q + 0.5 - lo) * 255 / (hi + 1 - lo), rounded half up, in integers; clamped.
inline std::uint8_t balance_level(std::uint32_t q, std::uint32_t lo, std::uint32_t hi) {
  if (q <= lo) q = lo;
  if (q >= hi) q = hi;
  const std::uint32_t den = hi + 1u - lo;
  const std::uint32_t level = ((2u * (q - lo) + 1u) * 255u + den) / (2u * den);
  return std::uint8_t(level > 255u ? 255u : level);
}

inline std::uint8_t gain_offset_level(float v, float gain, float offset) {
  const float y = std::nearbyint(gain * v + offset);
  return std::uint8_t(std::clamp(y, 0.0f, 255.0f));
}

}  // namespace aquavis::reference
