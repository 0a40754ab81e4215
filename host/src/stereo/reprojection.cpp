// Disparity to 3-D: reproject_to_points and depth_map (aquavis/point_cloud.hpp).
#include <cmath>
#include <limits>
#include <string>

#include "aquavis/error.hpp"
#include "aquavis/point_cloud.hpp"
#include "disparity_pixels.hpp"

namespace aquavis {

using namespace stereo_detail;

namespace {

void check_colour(const ConstImageView& colour, const ImageDesc& disparity) {
  if (colour.data == nullptr) return;
  check_view(colour, "colour image");
  if (colour.desc.format != PixelFormat::u8 || (colour.desc.channels != 1 && colour.desc.channels != 3))
    throw Error(ErrorKind::invalid_argument, "colour image: expected 8-bit grey or B,G,R, got " + to_string(colour.desc));
  if (colour.desc.width != disparity.width || colour.desc.height != disparity.height)
    throw Error(ErrorKind::invalid_argument, "colour image: " + to_string(colour.desc) +
                                                 " is not the size of the disparity map (" + to_string(disparity) + ")");
}

void check_options(const ReprojectOptions& options) {
  if (std::isnan(options.min_depth) || std::isnan(options.max_depth) || options.min_depth > options.max_depth)
    throw Error(ErrorKind::invalid_argument, "reprojection: depth limits must satisfy min depth <= max depth, got " +
                                                 std::to_string(options.min_depth) + " and " + std::to_string(options.max_depth));
}

}  // namespace

std::vector<CloudPoint> reproject_to_points(ConstImageView disparity16, ConstImageView colour, const std::array<double, 16>& q,
                                            const ReprojectOptions& options) {
  check_disparity(disparity16);
  check_colour(colour, disparity16.desc);
  check_q(q);
  check_options(options);
  const int width = disparity16.desc.width, height = disparity16.desc.height;
  const PixelRange range = options.region ? pixels_in(*options.region, width, height) : PixelRange{0, width, 0, height};
  std::vector<CloudPoint> points;
  if (range.empty()) return points;
  points.reserve(std::size_t(range.u1 - range.u0) * std::size_t(range.v1 - range.v0));
  for (int v = range.v0; v < range.v1; ++v) {
    const std::uint8_t* row = disparity16.row(v);
    const std::uint8_t* colour_row = colour.data ? colour.row(v) : nullptr;
    for (int u = range.u0; u < range.u1; ++u) {
      const std::int16_t d16 = disparity16_at(row, u);
      if (d16 < 0) continue;
      const Reprojected p = reproject_pixel(q, u, v, d16 / 16.0);
      if (!p.valid || !(p.z >= options.min_depth && p.z <= options.max_depth)) continue;
      CloudPoint point{float(p.x), float(p.y), float(p.z), 255, 255, 255};
      if (colour_row && colour.desc.channels == 3) {
        const std::uint8_t* bgr = colour_row + 3 * std::size_t(u);
        point.b = bgr[0], point.g = bgr[1], point.r = bgr[2];
      } else if (colour_row) {
        point.b = point.g = point.r = colour_row[u];
      }
      points.push_back(point);
    }
  }
  return points;
}

HostImage depth_map(ConstImageView disparity16, const std::array<double, 16>& q) {
  check_disparity(disparity16);
  check_q(q);
  const int width = disparity16.desc.width, height = disparity16.desc.height;
  HostImage depth(ImageDesc{width, height, 1, PixelFormat::f32});
  const ImageView out = depth.view();
  for (int v = 0; v < height; ++v) {
    const std::uint8_t* row = disparity16.row(v);
    float* z = reinterpret_cast<float*>(out.row(v));
    for (int u = 0; u < width; ++u) {
      const std::int16_t d16 = disparity16_at(row, u);
      const Reprojected p = d16 < 0 ? Reprojected{} : reproject_pixel(q, u, v, d16 / 16.0);
      z[u] = p.valid ? float(p.z) : std::numeric_limits<float>::quiet_NaN();
    }
  }
  return depth;
}

}  // namespace aquavis
