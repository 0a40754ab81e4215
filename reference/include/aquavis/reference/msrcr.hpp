// MSRCR reference: the specification every backend is checked against.
//
// For each channel c, with I_c = pixel + 1 (1..256):
//   MSR_c = sum_s w_s (ln I_c - ln B_s(I_c)),  w_s = 1/S,  B_s = a Gaussian of sigma_s, approximated by
//           `box_passes` extended-box passes along columns, then the same along rows (see box_blur.hpp);
//   CRF_c = ln(alpha I_c) - ln(sum_k I_k)  (colour only);   v_c = CRF_c * MSR_c  (grey: v = MSR);
//   output = simplest colour balance of v_c (histogram of 2^16 bins over (-32, 32)), or gain*v + offset.
// The order of every floating-point operation is pinned here; backends repeat it exactly.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "aquavis/image.hpp"
#include "aquavis/msrcr_params.hpp"
#include "aquavis/reference/box_blur.hpp"
#include "aquavis/reference/msrcr_pixel.hpp"  // gray_of_bgr, balance_bin, balance_level, gain_offset_level

namespace aquavis::reference {

// Value tables uploaded once per plan. All entries are double-precision values rounded to float.
struct MsrcrTables {
  std::array<float, 256> ln_cell{};         // ln(c_i), c_i = 1 + (i + 0.5)/256: cell centres of [1, 2)
  std::array<float, 256> inv_cell{};        // 1 / c_i
  std::array<float, 257> ln_pixel{};        // ln(i), i = 1..256
  std::array<float, 257> ln_alpha_pixel{};  // ln(alpha * i)
  std::array<float, 769> ln_sum{};          // ln(s), s = 3..768
};

// Everything a backend needs to run MSRCR on one image size; computed once on the host.
struct MsrcrPlan {
  MsrcrParams params;
  int width = 0, height = 0;
  int in_channels = 0;   // 1 or 3
  int out_channels = 0;  // 1 (grey) or 3
  std::vector<float> sigmas;                 // effective sigmas (after sigma_reference_width)
  std::vector<std::vector<BoxPass>> passes;  // per scale, per pass (the same list along both axes)
  float inv_scales = 1.0f;                   // w_s = 1/S as float
  std::uint32_t rank_lo = 0, rank_hi = 0;    // pixel ranks of the balance bounds (0-based)
  MsrcrTables tables;

  int scales() const { return int(sigmas.size()); }
  ImageDesc input_desc() const { return {width, height, in_channels, PixelFormat::u8}; }
  ImageDesc output_desc() const { return {width, height, out_channels, PixelFormat::u8}; }
  int planes() const { return out_channels * scales(); }  // blurred planes, [c][s]
};

// Throws Error(invalid_argument) for bad parameters or sizes.
MsrcrPlan plan_msrcr(const MsrcrParams& params, int width, int height, int in_channels);
MsrcrTables make_msrcr_tables(float alpha);

// The pinned logarithm (see kernels/common/msrcr_constants.h). x must be a positive normal float.
float msrcr_log(float x, const MsrcrTables& tables);

// Bounds [lo, hi] of the balance from a channel's histogram and the plan's ranks.
std::array<std::uint32_t, 2> balance_bounds(std::span<const std::uint32_t> histogram, std::uint32_t rank_lo,
                                            std::uint32_t rank_hi);

// Intermediates, for tests and for diagnosing a backend.
struct MsrcrIntermediates {
  std::vector<float> intensity;  // I = pixel + 1, [c][y][x]
  std::vector<float> blurred;    // [c][s][y][x]
  std::vector<float> retinex;    // v, [c][y][x]
  std::vector<std::uint32_t> bounds;  // balance bounds, [c][lo, hi] (balance output only)
};

// Runs MSRCR on `input` (plan.in_channels channels) into `output` (plan.out_channels channels).
void msrcr(const MsrcrPlan& plan, ConstImageView input, ImageView output,
           MsrcrIntermediates* intermediates = nullptr);
HostImage msrcr(const MsrcrParams& params, ConstImageView input);

}  // namespace aquavis::reference
