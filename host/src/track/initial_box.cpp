#include "initial_box.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "aquavis/error.hpp"

namespace aquavis {

std::string describe(const Box& b) {
  return std::to_string(b.x) + "," + std::to_string(b.y) + "," + std::to_string(b.w) + "," + std::to_string(b.h);
}

Box clip_initial_box(const Box& box, const ImageDesc& frame) {
  if (!std::isfinite(box.x) || !std::isfinite(box.y) || !std::isfinite(box.w) || !std::isfinite(box.h) || box.w <= 0 || box.h <= 0)
    throw Error(ErrorKind::invalid_argument, "the initial box " + describe(box) + " must be finite with a positive width and height");
  const int W = frame.width, H = frame.height;
  const double x0 = std::max(0.0, box.x), y0 = std::max(0.0, box.y);
  const double x1 = std::min(double(W), box.x + box.w), y1 = std::min(double(H), box.y + box.h);
  if (x1 - x0 < 1 || y1 - y0 < 1)
    throw Error(ErrorKind::invalid_argument, "the initial box " + describe(box) + " does not overlap the " + std::to_string(W) + "x" +
                                                 std::to_string(H) + " frame by a pixel");
  return {x0, y0, x1 - x0, y1 - y0};
}

}  // namespace aquavis
