// Dense disparity by semi-global matching (Hirschmuller, PAMI 2008) on a rectified grey pair: the
// reference of the stereo-matcher kernels. Every step is integer arithmetic, so every backend's
// disparities are these, bit for bit. The steps are separate functions so that a kernel can be checked
// stage by stage; sgm_disparity runs them in order. Constants: kernels/common/stereo_constants.h.
#pragma once
#include <cstdint>
#include <vector>

#include "aquavis/image.hpp"

namespace aquavis::reference {

// The defaults were chosen on the tuning split of the shared Middlebury scenes alone (bench/
// stereo-tuning.py; docs/benchmarks.md, "Stereo: tuning and validation"), where a missing disparity counts
// as an error: from OpenCV-like checks (P1 10, P2 120, uniqueness 10, left-right 1, speckle 100 / 2:
// tuning bad-2.0 18.4 %) to these (8.5 %; validation 9.8 % against StereoSGBM 3WAY's 22.1 %). Every pixel
// then gets a disparity; the checks stay one key away for maps that must leave doubtful pixels empty.
struct SgmParams {
  int min_disparity = 0;     // >= 0: the smallest disparity searched
  int num_disparities = 64;  // 1 .. AQV_STEREO_MAX_DISPARITIES: disparities min .. min + num - 1
  int paths = 8;             // 4 (left/right, up/down) or 8 (and the four diagonals)
  int p1 = 24;               // penalty of a one-disparity step between neighbours along a path
  int p2 = 150;              // penalty of a larger step; p1 <= p2 <= AQV_STEREO_MAX_P2
  // When > 0, P2 shrinks at intensity edges: P2 * g / (g + |I(p) - I(p - r)|) (integer division), never
  // below p1; 0 keeps P2 constant.
  int p2_gradient = 32;
  int outside_cost = 16;     // the matching cost of a disparity whose right pixel is left of the image
  int uniqueness = 0;        // percent, 0 = off: see select_disparities
  int lr_max_diff = -1;      // left-right consistency in whole disparities; < 0 = off
  bool subpixel = true;      // parabola fit of the aggregated costs, in 1/16 px
  int speckle_size = 0;      // filter_speckles: regions of at most this many pixels go; 0 = off
  int speckle_range = 2;     // filter_speckles: largest step inside a region, in whole disparities

  bool operator==(const SgmParams&) const = default;
};

// Throws Error(invalid_argument) naming the parameter that is out of range.
void check_sgm_params(const SgmParams& params);

// The matcher's output for a width x height pair: one channel of 16-bit signed disparity x 16.
ImageDesc disparity_desc(int width, int height);

// 9x7 census of a grey u8 image, two words per pixel (row-major, word 0 then word 1). Coordinates
// outside the image are clamped to its edge.
std::vector<std::uint32_t> census_transform(ConstImageView grey);

// The matching cost volume, [y][x][d] for d = 0 .. num_disparities - 1 (disparity min_disparity + d):
// the Hamming distance of the left census at x and the right census at x - disparity, or
// params.outside_cost where x - disparity < 0.
std::vector<std::uint8_t> matching_costs(const std::vector<std::uint32_t>& left_census,
                                         const std::vector<std::uint32_t>& right_census, int width, int height,
                                         const SgmParams& params);

// The path directions, in the order paths are summed: (1,0) (-1,0) (0,1) (0,-1) then the diagonals
// (1,1) (-1,-1) (-1,1) (1,-1); the first params.paths of them are used.
struct PathDirection {
  int dx, dy;
};
PathDirection path_direction(int index);

// The costs along one path direction r, [y][x][d]: at a path's first pixel (p - r outside the image)
// L = C; after it L(p, d) = C(p, d) + min(L(q, d), L(q, d - 1) + P1, L(q, d + 1) + P1, m + P2) - m with
// q = p - r, m = min over k of L(q, k), and P2 as SgmParams::p2_gradient says, from the left grey image.
std::vector<std::uint16_t> path_costs(const std::vector<std::uint8_t>& costs, ConstImageView left_grey,
                                      PathDirection r, const SgmParams& params);

// S(p, d): the sum of path_costs over the params.paths directions.
std::vector<std::uint16_t> aggregated_costs(const std::vector<std::uint8_t>& costs, ConstImageView left_grey,
                                            const SgmParams& params);

// Disparity x 16 per left pixel from S (disparity_desc, AQV_STEREO_INVALID where none), in this order:
//  1. d* = argmin_d S(p, d), the smallest d on ties;
//  2. uniqueness (when > 0): invalid if some d with |d - d*| > 1 has S(d) * (100 - u) < S(d*) * 100;
//  3. left-right consistency (when lr_max_diff >= 0): the right pixel xr = x - (min + d*), if inside the
//     image, has its own winner dR = argmin over d of S((xr + min + d, y), d) among the d whose left pixel
//     is inside the image, smallest d on ties; invalid if |d* - dR| > lr_max_diff;
//  4. sub-pixel (when on and 0 < d* < num - 1): a = S(d* - 1), b = S(d* + 1), e = max(a + b - 2 S(d*), 1),
//     offset = floor((16 (a - b) + e) / (2 e)) in [-8, 8]; else offset 0.
// The result is 16 (min + d*) + offset.
void select_disparities(const std::vector<std::uint16_t>& aggregated, int width, int height, const SgmParams& params,
                        ImageView disparity);

// OpenCV's filterSpeckles on disparity x 16: 4-connected regions of valid pixels (>= 0) whose
// neighbours differ by at most 16 * speckle_range become AQV_STEREO_INVALID when they have at most
// speckle_size pixels. In place; returns the pixels it cleared. speckle_size 0 does nothing.
std::int64_t filter_speckles(ImageView disparity, int speckle_size, int speckle_range);

// The whole matcher: census, costs, aggregation, selection and the speckle filter. Left and right are
// rectified grey u8 images of one size.
HostImage sgm_disparity(ConstImageView left_grey, ConstImageView right_grey, const SgmParams& params);

}  // namespace aquavis::reference
