// The stereo-matcher family's checks, for every backend.
#include "aquavis/ops/stereo_matcher.hpp"

#include <string>

#include "aquavis/error.hpp"

namespace aquavis {

void StereoMatcher::check(const Spec& spec) {
  if (spec.width < 1 || spec.height < 1)
    throw Error(ErrorKind::invalid_argument, "stereo matching needs a non-empty image, got " + std::to_string(spec.width) + "x" +
                                                 std::to_string(spec.height));
  reference::check_sgm_params(spec.params);
}

StereoMatcher::StereoMatcher(const Spec& spec)
    : input_{spec.width, spec.height, 1, PixelFormat::u8},
      output_(reference::disparity_desc(spec.width, spec.height)),
      params_(spec.params) {}

void StereoMatcher::enqueue(Stream& stream, const DeviceImage& left, const DeviceImage& right, DeviceImage& disparity) {
  if (!(left.desc() == input_) || !(right.desc() == input_) || !(disparity.desc() == output_))
    throw Error(ErrorKind::invalid_argument, "stereo matcher planned for " + to_string(input_) + " pairs -> " + to_string(output_) +
                                                 ", got " + to_string(left.desc()) + " / " + to_string(right.desc()) + " -> " +
                                                 to_string(disparity.desc()));
  record(stream, left, right, disparity);
}

}  // namespace aquavis
