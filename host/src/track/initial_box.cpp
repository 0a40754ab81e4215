#include "initial_box.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "aquavis/error.hpp"

namespace aquavis {

std::string describe(const Box& b) {
  std::ostringstream out;  // shortest readable form: the user's own numbers back, not 1000000000.000000
  out << b.x << "," << b.y << "," << b.w << "," << b.h;
  return out.str();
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
  // A box over the whole frame (0,0,1e9,1e9 is a slip of the keyboard, not a target) leaves nothing
  // to tell the target from: every tracker learns it against its surroundings.
  if (x1 - x0 >= W && y1 - y0 >= H)
    throw Error(ErrorKind::invalid_argument, "the initial box " + describe(box) + " covers the whole " + std::to_string(W) + "x" +
                                                 std::to_string(H) + " frame: nothing is left to tell the target from");
  return {x0, y0, x1 - x0, y1 - y0};
}

}  // namespace aquavis
