#include "aquavis/reference/stereo_sgm.hpp"

#include <algorithm>
#include <bit>
#include <cstdlib>
#include <string>

#include "aquavis/error.hpp"
#include "stereo_constants.h"

namespace aquavis::reference {
namespace {

[[noreturn]] void bad(const std::string& what) { throw Error(ErrorKind::invalid_argument, "stereo: " + what); }

void check_grey(ConstImageView v, const char* what) {
  check_view(v, what);
  if (v.desc.channels != 1 || v.desc.format != PixelFormat::u8)
    bad(std::string(what) + " must be grey u8, got " + to_string(v.desc));
}

std::size_t cell(int x, int y, int width, int d, int disparities) {
  return (std::size_t(y) * std::size_t(width) + std::size_t(x)) * std::size_t(disparities) + std::size_t(d);
}

}  // namespace

void check_sgm_params(const SgmParams& p) {
  if (p.min_disparity < 0) bad("min_disparity must be >= 0, got " + std::to_string(p.min_disparity));
  if (p.num_disparities < 1 || p.num_disparities > AQV_STEREO_MAX_DISPARITIES)
    bad("num_disparities must be in [1, " + std::to_string(AQV_STEREO_MAX_DISPARITIES) + "], got " + std::to_string(p.num_disparities));
  if (p.paths != 4 && p.paths != 8) bad("paths must be 4 or 8, got " + std::to_string(p.paths));
  if (p.p1 < 0 || p.p1 > p.p2 || p.p2 > AQV_STEREO_MAX_P2)
    bad("penalties must satisfy 0 <= p1 <= p2 <= " + std::to_string(AQV_STEREO_MAX_P2) + ", got p1 " + std::to_string(p.p1) +
        ", p2 " + std::to_string(p.p2));
  if (p.p2_gradient < 0 || p.p2_gradient > 255) bad("p2_gradient must be in [0, 255], got " + std::to_string(p.p2_gradient));
  if (p.outside_cost < 0 || p.outside_cost > AQV_CENSUS_BITS)
    bad("outside_cost must be in [0, " + std::to_string(AQV_CENSUS_BITS) + "], got " + std::to_string(p.outside_cost));
  if (p.uniqueness < 0 || p.uniqueness > 99) bad("uniqueness must be in [0, 99] percent, got " + std::to_string(p.uniqueness));
  if (p.lr_max_diff > AQV_STEREO_MAX_DISPARITIES) bad("lr_max_diff must be < 0 (off) or a disparity count, got " + std::to_string(p.lr_max_diff));
  if (p.speckle_size < 0) bad("speckle_size must be >= 0, got " + std::to_string(p.speckle_size));
  if (p.speckle_range < 0 || p.speckle_range > AQV_STEREO_MAX_DISPARITIES)
    bad("speckle_range must be in [0, " + std::to_string(AQV_STEREO_MAX_DISPARITIES) + "], got " + std::to_string(p.speckle_range));
}

ImageDesc disparity_desc(int width, int height) { return ImageDesc{width, height, 1, PixelFormat::s16}; }

std::vector<std::uint32_t> census_transform(ConstImageView grey) {
  check_grey(grey, "census input");
  const int w = grey.desc.width, h = grey.desc.height;
  std::vector<std::uint32_t> out(std::size_t(w) * std::size_t(h) * 2, 0u);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int centre = grey.row(y)[x];
      std::uint32_t words[2] = {0u, 0u};
      int bit = 0;
      for (int dy = -AQV_CENSUS_HALF_HEIGHT; dy <= AQV_CENSUS_HALF_HEIGHT; ++dy)
        for (int dx = -AQV_CENSUS_HALF_WIDTH; dx <= AQV_CENSUS_HALF_WIDTH; ++dx) {
          if (dx == 0 && dy == 0) continue;
          const int sx = std::clamp(x + dx, 0, w - 1), sy = std::clamp(y + dy, 0, h - 1);
          if (grey.row(sy)[sx] < centre) words[bit / 32] |= 1u << (bit % 32);
          ++bit;
        }
      const std::size_t i = (std::size_t(y) * std::size_t(w) + std::size_t(x)) * 2;
      out[i] = words[0];
      out[i + 1] = words[1];
    }
  return out;
}

std::vector<std::uint8_t> matching_costs(const std::vector<std::uint32_t>& left_census,
                                         const std::vector<std::uint32_t>& right_census, int width, int height,
                                         const SgmParams& params) {
  check_sgm_params(params);
  const std::size_t words = std::size_t(width) * std::size_t(height) * 2;
  if (width < 1 || height < 1 || left_census.size() != words || right_census.size() != words)
    bad("census words do not match a " + std::to_string(width) + "x" + std::to_string(height) + " pair");
  const int nd = params.num_disparities;
  std::vector<std::uint8_t> costs(std::size_t(width) * std::size_t(height) * std::size_t(nd));
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::size_t l = (std::size_t(y) * std::size_t(width) + std::size_t(x)) * 2;
      for (int d = 0; d < nd; ++d) {
        const int xr = x - (params.min_disparity + d);
        std::uint8_t cost = std::uint8_t(params.outside_cost);
        if (xr >= 0) {
          const std::size_t r = (std::size_t(y) * std::size_t(width) + std::size_t(xr)) * 2;
          cost = std::uint8_t(std::popcount(left_census[l] ^ right_census[r]) + std::popcount(left_census[l + 1] ^ right_census[r + 1]));
        }
        costs[cell(x, y, width, d, nd)] = cost;
      }
    }
  return costs;
}

PathDirection path_direction(int index) {
  static constexpr PathDirection directions[8] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {-1, -1}, {-1, 1}, {1, -1}};
  if (index < 0 || index >= 8) bad("path index must be in [0, 8), got " + std::to_string(index));
  return directions[index];
}

std::vector<std::uint16_t> path_costs(const std::vector<std::uint8_t>& costs, ConstImageView left_grey,
                                      PathDirection r, const SgmParams& params) {
  check_sgm_params(params);
  check_grey(left_grey, "left image");
  const int w = left_grey.desc.width, h = left_grey.desc.height, nd = params.num_disparities;
  if (costs.size() != std::size_t(w) * std::size_t(h) * std::size_t(nd)) bad("cost volume does not match the left image");
  std::vector<std::uint16_t> out(costs.size());
  // Visiting rows, then columns, in the direction's order reaches q = p - r before p.
  const int y0 = r.dy >= 0 ? 0 : h - 1, y_end = r.dy >= 0 ? h : -1, y_step = r.dy >= 0 ? 1 : -1;
  const int x0 = r.dx >= 0 ? 0 : w - 1, x_end = r.dx >= 0 ? w : -1, x_step = r.dx >= 0 ? 1 : -1;
  for (int y = y0; y != y_end; y += y_step)
    for (int x = x0; x != x_end; x += x_step) {
      const int qx = x - r.dx, qy = y - r.dy;
      if (qx < 0 || qx >= w || qy < 0 || qy >= h) {
        for (int d = 0; d < nd; ++d) out[cell(x, y, w, d, nd)] = costs[cell(x, y, w, d, nd)];
        continue;
      }
      const std::uint16_t* prev = &out[cell(qx, qy, w, 0, nd)];
      int m = prev[0];
      for (int d = 1; d < nd; ++d) m = std::min(m, int(prev[d]));
      int p2 = params.p2;
      if (params.p2_gradient > 0) {
        const int step = std::abs(int(left_grey.row(y)[x]) - int(left_grey.row(qy)[qx]));
        p2 = std::max(params.p1, params.p2 * params.p2_gradient / (params.p2_gradient + step));
      }
      for (int d = 0; d < nd; ++d) {
        int best = std::min(int(prev[d]), m + p2);
        if (d > 0) best = std::min(best, prev[d - 1] + params.p1);
        if (d + 1 < nd) best = std::min(best, prev[d + 1] + params.p1);
        out[cell(x, y, w, d, nd)] = std::uint16_t(costs[cell(x, y, w, d, nd)] + best - m);
      }
    }
  return out;
}

std::vector<std::uint16_t> aggregated_costs(const std::vector<std::uint8_t>& costs, ConstImageView left_grey,
                                            const SgmParams& params) {
  std::vector<std::uint16_t> sum(costs.size(), 0);
  for (int i = 0; i < params.paths; ++i) {
    const std::vector<std::uint16_t> path = path_costs(costs, left_grey, path_direction(i), params);
    for (std::size_t j = 0; j < sum.size(); ++j) sum[j] = std::uint16_t(sum[j] + path[j]);
  }
  return sum;
}

void select_disparities(const std::vector<std::uint16_t>& aggregated, int width, int height, const SgmParams& params,
                        ImageView disparity) {
  check_sgm_params(params);
  check_view(disparity, "disparity output");
  if (!(disparity.desc == disparity_desc(width, height)))
    bad("disparity output is " + to_string(disparity.desc) + ", expected " + to_string(disparity_desc(width, height)));
  const int nd = params.num_disparities, md = params.min_disparity;
  if (aggregated.size() != std::size_t(width) * std::size_t(height) * std::size_t(nd)) bad("aggregated costs do not match the output");
  std::vector<int> right_winner(static_cast<std::size_t>(width));
  for (int y = 0; y < height; ++y) {
    // The right image's winners on this row, from the same costs seen from the right pixel.
    for (int xr = 0; xr < width; ++xr) {
      int best = -1, best_cost = 0;
      for (int d = 0; d < nd; ++d) {
        const int x = xr + md + d;
        if (x >= width) break;
        const int s = aggregated[cell(x, y, width, d, nd)];
        if (best < 0 || s < best_cost) best = d, best_cost = s;
      }
      right_winner[std::size_t(xr)] = best;
    }
    auto* out = reinterpret_cast<std::int16_t*>(disparity.row(y));
    for (int x = 0; x < width; ++x) {
      const std::uint16_t* s = &aggregated[cell(x, y, width, 0, nd)];
      int best = 0;
      for (int d = 1; d < nd; ++d)
        if (s[d] < s[best]) best = d;
      const int smin = s[best];
      bool valid = true;
      if (params.uniqueness > 0)
        for (int d = 0; d < nd && valid; ++d)
          if (std::abs(d - best) > 1 && s[d] * (100 - params.uniqueness) < smin * 100) valid = false;
      if (valid && params.lr_max_diff >= 0) {
        const int xr = x - (md + best);
        if (xr >= 0 && std::abs(best - right_winner[std::size_t(xr)]) > params.lr_max_diff) valid = false;
      }
      if (!valid) {
        out[x] = AQV_STEREO_INVALID;
        continue;
      }
      int offset = 0;
      if (params.subpixel && best > 0 && best + 1 < nd) {
        const int a = s[best - 1], b = s[best + 1];
        const int e = std::max(a + b - 2 * smin, 1);
        // floor((16 (a - b) + e) / (2 e)) with a non-negative dividend: 16 |a - b| <= 16 e, so adding
        // 32 e keeps it positive, and the quotient is then 16 too large.
        offset = int(unsigned(16 * (a - b) + e + 32 * e) / unsigned(2 * e)) - 16;
      }
      out[x] = std::int16_t(AQV_STEREO_SUBPIXEL_SCALE * (md + best) + offset);
    }
  }
}

std::int64_t filter_speckles(ImageView disparity, int speckle_size, int speckle_range) {
  check_view(disparity, "disparity");
  if (disparity.desc.channels != 1 || disparity.desc.format != PixelFormat::s16) bad("speckle filter takes s16 disparity, got " + to_string(disparity.desc));
  if (speckle_size < 0 || speckle_range < 0) bad("speckle size and range must be >= 0");
  if (speckle_size == 0) return 0;
  const int w = disparity.desc.width, h = disparity.desc.height, max_step = AQV_STEREO_SUBPIXEL_SCALE * speckle_range;
  auto at = [&](int x, int y) -> std::int16_t& { return reinterpret_cast<std::int16_t*>(disparity.row(y))[x]; };
  std::vector<std::uint8_t> seen(std::size_t(w) * std::size_t(h), 0);
  std::vector<int> region, stack;
  std::int64_t cleared = 0;
  for (int y0 = 0; y0 < h; ++y0)
    for (int x0 = 0; x0 < w; ++x0) {
      if (seen[std::size_t(y0) * std::size_t(w) + std::size_t(x0)] || at(x0, y0) < 0) continue;
      region.clear();
      stack.assign(1, y0 * w + x0);
      seen[std::size_t(y0) * std::size_t(w) + std::size_t(x0)] = 1;
      while (!stack.empty()) {
        const int i = stack.back();
        stack.pop_back();
        region.push_back(i);
        const int x = i % w, y = i / w, v = at(x, y);
        const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
        for (int k = 0; k < 4; ++k) {
          if (nx[k] < 0 || nx[k] >= w || ny[k] < 0 || ny[k] >= h) continue;
          const std::size_t j = std::size_t(ny[k]) * std::size_t(w) + std::size_t(nx[k]);
          const int u = at(nx[k], ny[k]);
          if (seen[j] || u < 0 || std::abs(u - v) > max_step) continue;
          seen[j] = 1;
          stack.push_back(int(j));
        }
      }
      if (region.size() <= std::size_t(speckle_size)) {
        for (int i : region) at(i % w, i / w) = AQV_STEREO_INVALID;
        cleared += std::int64_t(region.size());
      }
    }
  return cleared;
}

HostImage sgm_disparity(ConstImageView left_grey, ConstImageView right_grey, const SgmParams& params) {
  check_sgm_params(params);
  check_grey(left_grey, "left image");
  check_grey(right_grey, "right image");
  if (!(left_grey.desc == right_grey.desc))
    bad("left and right images differ in size: " + to_string(left_grey.desc) + " and " + to_string(right_grey.desc));
  const int w = left_grey.desc.width, h = left_grey.desc.height;
  const std::vector<std::uint8_t> costs =
      matching_costs(census_transform(left_grey), census_transform(right_grey), w, h, params);
  HostImage disparity(disparity_desc(w, h));
  select_disparities(aggregated_costs(costs, left_grey, params), w, h, params, disparity.view());
  filter_speckles(disparity.view(), params.speckle_size, params.speckle_range);
  return disparity;
}

}  // namespace aquavis::reference
