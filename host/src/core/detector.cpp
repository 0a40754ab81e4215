#include "aquavis/detector.hpp"

#include "aquavis/error.hpp"
#include "aquavis/reference/morphology.hpp"

namespace aquavis {

Detector::Detector(Device& device, DetectorParams params) : device_(device), params_(std::move(params)) {
  validate(params_.background);
  if (params_.erosions < 0 || params_.dilations < 0 || params_.min_area < 1)
    throw Error(ErrorKind::invalid_argument, "detector: erosions and dilations must be >= 0 and min area >= 1");
  stream_ = device_.create_stream();
}

Detection Detector::detect(ConstImageView frame) {
  check_view(frame, "frame");
  if (!model_) {
    model_ = device_.create_background_model(params_.background, frame.desc);
    frame_ = device_.create_image(frame.desc);
    mask_ = device_.create_image(ImageDesc{frame.desc.width, frame.desc.height, 1, PixelFormat::u8});
  } else if (!(frame.desc == model_->frame_desc())) {
    throw Error(ErrorKind::invalid_argument, "frame is " + to_string(frame.desc) + " but the first frame was " +
                                                 to_string(model_->frame_desc()));
  }
  Detection d;
  d.mask = HostImage(mask_->desc());
  device_.upload(*stream_, frame, *frame_);
  model_->enqueue(*stream_, *frame_, *mask_);
  device_.download(*stream_, *mask_, d.mask.view());
  stream_->finish();
  reference::open_mask(d.mask.view(), params_.erosions, params_.dilations);
  d.regions = reference::connected_regions(d.mask.view(), params_.min_area);
  if (const auto* t = reference::largest_region(d.regions)) d.target = *t;
  return d;
}

}  // namespace aquavis
