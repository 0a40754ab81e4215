// Shape checks shared by every backend's cross-correlation and siam-feature ops.
#include <string>

#include "aquavis/device.hpp"
#include "aquavis/error.hpp"

namespace aquavis {

std::string to_string(const reference::TensorShape& s) {
  return std::to_string(s.count) + "x" + std::to_string(s.channels) + "x" + std::to_string(s.height) + "x" +
         std::to_string(s.width);
}

void CrossCorrelation::check_tensors(const DeviceTensor& templ, const DeviceTensor& search, const DeviceTensor& out) const {
  const reference::XCorrPlan& p = plan();
  auto check = [](const DeviceTensor& t, const reference::TensorShape& want, const char* what) {
    if (!(t.shape() == want))
      throw Error(ErrorKind::invalid_argument, std::string("cross-correlation ") + what + " tensor is " + to_string(t.shape()) +
                                                   ", the plan needs " + to_string(want));
  };
  check(templ, p.template_shape(), "template");
  check(search, p.search_shape(), "search");
  check(out, p.output_shape(), "output");
}

void SiamFeatures::check_call(const DeviceImage& frame, std::size_t crops, const DeviceTensor& out) const {
  if (!(frame.desc() == frame_desc()))
    throw Error(ErrorKind::invalid_argument, "siam features planned for " + to_string(frame_desc()) + " frames got " + to_string(frame.desc()));
  if (crops < 1 || crops > std::size_t(max_crops()))
    throw Error(ErrorKind::invalid_argument, "siam features: " + std::to_string(crops) + " crops, the plan takes 1.." +
                                                 std::to_string(max_crops()));
  const reference::TensorShape& s = out.shape();
  if (s.count < int(crops) || s.channels != AQV_SIAM_CHANNELS || s.height != cells() || s.width != cells())
    throw Error(ErrorKind::invalid_argument, "siam features output tensor is " + to_string(s) + ", " + std::to_string(crops) +
                                                 " crops need at least " + std::to_string(crops) + "x" +
                                                 std::to_string(AQV_SIAM_CHANNELS) + "x" + std::to_string(cells()) + "x" +
                                                 std::to_string(cells()));
}

void validate_siam_features_plan(const ImageDesc& frame, int cells, int max_crops) {
  if (frame.format != PixelFormat::u8 || (frame.channels != 1 && frame.channels != 3) || frame.width < 1 || frame.height < 1)
    throw Error(ErrorKind::invalid_argument, "siam features need 8-bit grey or B,G,R frames, got " + to_string(frame));
  if (cells < 1 || cells > 64) throw Error(ErrorKind::invalid_argument, "siam features: cells " + std::to_string(cells) + " outside 1..64");
  if (max_crops < 1 || max_crops > 64)
    throw Error(ErrorKind::invalid_argument, "siam features: max_crops " + std::to_string(max_crops) + " outside 1..64");
}

}  // namespace aquavis
