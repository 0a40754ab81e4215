// The Device's resource calls: every argument check of images, tensors and transfers, written once for
// all backends; the backend's hook runs only with arguments that passed.
#include "aquavis/device.hpp"

#include <string>

#include "aquavis/error.hpp"

namespace aquavis {

std::string to_string(const reference::TensorShape& s) {
  return std::to_string(s.count) + "x" + std::to_string(s.channels) + "x" + std::to_string(s.height) + "x" +
         std::to_string(s.width);
}

std::unique_ptr<DeviceImage> Device::create_image(const ImageDesc& desc) {
  check_desc(desc, "device image");
  return new_image(desc);
}

void Device::upload(Stream& stream, ConstImageView src, DeviceImage& dst) {
  check_view(src, "upload source");
  if (!(src.desc == dst.desc()))
    throw Error(ErrorKind::invalid_argument, "upload of " + to_string(src.desc) + " into " + to_string(dst.desc()));
  record_upload(stream, src, dst);
}

void Device::download(Stream& stream, const DeviceImage& src, ImageView dst) {
  check_view(dst, "download target");
  if (!(dst.desc == src.desc()))
    throw Error(ErrorKind::invalid_argument, "download of " + to_string(src.desc()) + " into " + to_string(dst.desc));
  record_download(stream, src, dst);
}

std::unique_ptr<DeviceTensor> Device::create_tensor(const reference::TensorShape& shape) {
  if (shape.count < 1 || shape.channels < 1 || shape.height < 1 || shape.width < 1)
    throw Error(ErrorKind::invalid_argument, "tensor shape " + to_string(shape) + " has an empty dimension");
  return new_tensor(shape);
}

void Device::upload_tensor(Stream& stream, const float* src, DeviceTensor& dst) {
  if (!src) throw Error(ErrorKind::invalid_argument, "tensor upload from a null pointer");
  record_upload_tensor(stream, src, dst);
}

void Device::download_tensor(Stream& stream, const DeviceTensor& src, float* dst) {
  if (!dst) throw Error(ErrorKind::invalid_argument, "tensor download into a null pointer");
  record_download_tensor(stream, src, dst);
}

}  // namespace aquavis
