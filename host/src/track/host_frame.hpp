// A tracker's own device image for the frames a caller hands it on the host (Tracker::init/update with
// a ConstImageView): made for the first frame's desc, made again when a new start has another desc.
#pragma once
#include <memory>

#include "aquavis/device.hpp"

namespace aquavis {

class HostFrameImage {
 public:
  explicit HostFrameImage(Device& device) : device_(device) {}
  // Records the upload of `frame` (a checked view) on `stream`; the image holds it once that work runs.
  const DeviceImage& upload(Stream& stream, ConstImageView frame) {
    if (!image_ || !(image_->desc() == frame.desc)) image_ = device_.create_image(frame.desc);
    device_.upload(stream, frame, *image_);
    return *image_;
  }

 private:
  Device& device_;
  std::unique_ptr<DeviceImage> image_;
};

}  // namespace aquavis
