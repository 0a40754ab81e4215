// The siam-features family's checks, for every backend.
#include "aquavis/ops/siam_features.hpp"

namespace aquavis {

void SiamFeatures::check(const Spec& spec) {
  const ImageDesc& frame = spec.frame;
  if (frame.format != PixelFormat::u8 || (frame.channels != 1 && frame.channels != 3) || frame.width < 1 || frame.height < 1)
    throw Error(ErrorKind::invalid_argument, "siam features need 8-bit grey or B,G,R frames, got " + to_string(frame));
  if (spec.cells < 1 || spec.cells > 64)
    throw Error(ErrorKind::invalid_argument, "siam features: cells " + std::to_string(spec.cells) + " outside 1..64");
  if (spec.max_crops < 1 || spec.max_crops > 64)
    throw Error(ErrorKind::invalid_argument, "siam features: max_crops " + std::to_string(spec.max_crops) + " outside 1..64");
}

void SiamFeatures::enqueue(Stream& stream, const DeviceImage& frame, const std::vector<reference::siam::CropWindow>& crops,
                           reference::siam::FillColour fill, DeviceTensor& out) {
  if (!(frame.desc() == frame_desc()))
    throw Error(ErrorKind::invalid_argument, "siam features planned for " + to_string(frame_desc()) + " frames got " +
                                                 to_string(frame.desc()));
  if (crops.empty() || crops.size() > std::size_t(max_crops()))
    throw Error(ErrorKind::invalid_argument, "siam features: " + std::to_string(crops.size()) + " crops, the plan takes 1.." +
                                                 std::to_string(max_crops()));
  const reference::TensorShape& s = out.shape();
  if (s.count < int(crops.size()) || s.channels != AQV_SIAM_CHANNELS || s.height != cells() || s.width != cells())
    throw Error(ErrorKind::invalid_argument, "siam features output tensor is " + to_string(s) + ", " +
                                                 std::to_string(crops.size()) + " crops need at least " +
                                                 std::to_string(crops.size()) + "x" + std::to_string(AQV_SIAM_CHANNELS) + "x" +
                                                 std::to_string(cells()) + "x" + std::to_string(cells()));
  record(stream, frame, crops, fill, out);
}

}  // namespace aquavis
