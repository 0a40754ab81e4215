// What the stereo sources share about a disparity map: its checks, reading a sample, reprojecting one
// pixel with Q, and the pixels of a box.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "aquavis/box.hpp"
#include "aquavis/error.hpp"
#include "aquavis/image.hpp"

namespace aquavis::stereo_detail {

inline void check_disparity(const ConstImageView& disparity) {
  check_view(disparity, "disparity map");
  if (disparity.desc.format != PixelFormat::s16 || disparity.desc.channels != 1)
    throw Error(ErrorKind::invalid_argument,
                "disparity map: expected one channel of s16 (disparity x 16), got " + to_string(disparity.desc));
}

inline void check_q(const std::array<double, 16>& q) {
  for (double v : q)
    if (!std::isfinite(v)) throw Error(ErrorKind::invalid_argument, "reprojection matrix Q: every element must be finite");
}

// Disparity x 16 of pixel u in a row (memcpy: the row need not be 2-byte aligned).
inline std::int16_t disparity16_at(const std::uint8_t* row, int u) {
  std::int16_t value;
  std::memcpy(&value, row + 2 * std::size_t(u), sizeof value);
  return value;
}

struct Reprojected {
  double x = 0, y = 0, z = 0;
  bool valid = false;  // W > 0
};

inline Reprojected reproject_pixel(const std::array<double, 16>& q, double u, double v, double d) {
  const double w = q[12] * u + q[13] * v + q[14] * d + q[15];
  if (!(w > 0)) return {};
  return {(q[0] * u + q[1] * v + q[2] * d + q[3]) / w, (q[4] * u + q[5] * v + q[6] * d + q[7]) / w,
          (q[8] * u + q[9] * v + q[10] * d + q[11]) / w, true};
}

// The pixels whose centre (u + 0.5, v + 0.5) lies in [x, x + w) x [y, y + h), clipped to the image;
// half-open ranges, empty when the box misses the image or has no area.
struct PixelRange {
  int u0 = 0, u1 = 0, v0 = 0, v1 = 0;
  bool empty() const { return u1 <= u0 || v1 <= v0; }
};

inline PixelRange pixels_in(const Box& box, int width, int height) {
  if (!std::isfinite(box.x) || !std::isfinite(box.y) || !std::isfinite(box.w) || !std::isfinite(box.h))
    throw Error(ErrorKind::invalid_argument, "box: x, y, w and h must be finite");
  const auto first = [](double edge, int size) { return int(std::clamp(std::ceil(edge - 0.5), 0.0, double(size))); };
  return {first(box.x, width), first(box.x + box.w, width), first(box.y, height), first(box.y + box.h, height)};
}

}  // namespace aquavis::stereo_detail
