// The visual altimeter and the range to a target: depth_in_box (aquavis/depth.hpp).
#include <algorithm>
#include <cmath>
#include <vector>

#include "aquavis/depth.hpp"
#include "disparity_pixels.hpp"

namespace aquavis {

using namespace stereo_detail;

namespace {

// The p-quantile by linear interpolation between the order statistics at (n - 1) p (numpy's default).
// nth_element in place: O(n), and the order it leaves is good for the next call.
double quantile(std::vector<double>& values, double p) {
  const double rank = double(values.size() - 1) * p;
  const std::size_t low = std::size_t(rank);
  const auto at_low = values.begin() + std::ptrdiff_t(low);
  std::nth_element(values.begin(), at_low, values.end());
  const double fraction = rank - double(low);
  if (fraction == 0) return *at_low;
  const double next = *std::min_element(at_low + 1, values.end());  // nth_element leaves only larger ones after
  return *at_low + fraction * (next - *at_low);
}

}  // namespace

std::optional<DepthStats> depth_in_box(ConstImageView disparity16, const std::array<double, 16>& q, const Box& box) {
  check_disparity(disparity16);
  check_q(q);
  const PixelRange range = pixels_in(box, disparity16.desc.width, disparity16.desc.height);
  std::vector<double> depths;
  if (!range.empty()) depths.reserve(std::size_t(range.u1 - range.u0) * std::size_t(range.v1 - range.v0));
  for (int v = range.v0; v < range.v1; ++v) {
    const std::uint8_t* row = disparity16.row(v);
    for (int u = range.u0; u < range.u1; ++u) {
      const std::int16_t d16 = disparity16_at(row, u);
      if (d16 < 0) continue;
      const Reprojected p = reproject_pixel(q, u, v, d16 / 16.0);
      if (p.valid) depths.push_back(p.z);
    }
  }
  if (depths.empty()) return std::nullopt;
  DepthStats stats;
  stats.samples = depths.size();
  const double q1 = quantile(depths, 0.25), q3 = quantile(depths, 0.75);
  stats.median = quantile(depths, 0.5);
  stats.iqr = q3 - q1;
  for (double& z : depths) z = std::abs(z - stats.median);
  stats.mad = quantile(depths, 0.5);
  return stats;
}

}  // namespace aquavis
