// Depth and depth resolution of a rectified horizontal rig (aquavis/depth.hpp).
#include <cmath>
#include <string>

#include "aquavis/depth.hpp"
#include "aquavis/error.hpp"

namespace aquavis {

namespace {

void check_positive(double value, const char* name) {
  if (!std::isfinite(value) || !(value > 0))
    throw Error(ErrorKind::invalid_argument, std::string("stereo rig: ") + name + " must be finite and positive, got " + std::to_string(value));
}

}  // namespace

double depth_from_disparity(double focal_px, double baseline, double disparity_px) {
  check_positive(focal_px, "focal length (px)");
  check_positive(baseline, "baseline");
  check_positive(disparity_px, "disparity (px)");
  return focal_px * baseline / disparity_px;
}

// Z = f B / d, so dZ/dd = -f B / d^2 = -Z^2 / (f B).
double depth_resolution(double focal_px, double baseline, double depth) {
  check_positive(focal_px, "focal length (px)");
  check_positive(baseline, "baseline");
  check_positive(depth, "depth");
  return depth * depth / (focal_px * baseline);
}

}  // namespace aquavis
