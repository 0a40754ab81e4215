// The pinned logarithm of the MSRCR kernels (see kernels/common/msrcr_constants.h), inline so that the
// CPU path can vectorise it. Only correctly rounded operations, so every backend gets the same bits.
#pragma once
#include <bit>
#include <cstdint>

#include "msrcr_constants.h"

namespace aquavis::reference {

// x must be a positive normal float. ln_cell / inv_cell: ln(c_i) and 1/c_i at the 256 cell centres of [1, 2).
inline float msrcr_log(float x, const float* ln_cell, const float* inv_cell) {
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(x);
  const int exponent = int((bits >> 23) & 0xffu) - 127;
  const std::uint32_t cell = (bits >> (23 - AQV_LOG_TABLE_BITS)) & (AQV_LOG_TABLE_SIZE - 1);
  const float m = std::bit_cast<float>((bits & 0x007fffffu) | 0x3f800000u);  // [1, 2)
  const float centre = std::bit_cast<float>(0x3f800000u | (cell << (23 - AQV_LOG_TABLE_BITS)) |
                                            (1u << (22 - AQV_LOG_TABLE_BITS)));  // exact cell centre
  const float t = (m - centre) * inv_cell[cell];                                 // |t| < 2^-9
  // log1p(t) = t - t^2/2 + t^3/3 - t^4/4 by Horner; truncation error < 2^-47.
  float p = -0.25f;
  p = p * t + 0.333333343f;
  p = p * t - 0.5f;
  p = p * t + 1.0f;
  p = p * t;
  return float(exponent) * AQV_LN2 + (ln_cell[cell] + p);
}

}  // namespace aquavis::reference
