#include "aquavis/enhancer.hpp"

#include "aquavis/error.hpp"
#include "aquavis/ops/msrcr.hpp"

namespace aquavis {

FrameEnhancer::FrameEnhancer(Device& device, MsrcrParams params) : device_(device), params_(std::move(params)) {
  validate(params_);
  stream_ = device_.create_stream();
}

void FrameEnhancer::record(ConstImageView frame) {
  check_view(frame, "frame");
  if (!msrcr_) {
    msrcr_ = make_msrcr(device_, params_, frame.desc);
    src_ = device_.create_image(msrcr_->input_desc());
    dst_ = device_.create_image(msrcr_->output_desc());
  } else if (!(frame.desc == msrcr_->input_desc())) {
    throw Error(ErrorKind::invalid_argument, "frame is " + to_string(frame.desc) + " but the first frame was " +
                                                 to_string(msrcr_->input_desc()));
  }
  device_.upload(*stream_, frame, *src_);
  msrcr_->enqueue(*stream_, *src_, *dst_);
}

HostImage FrameEnhancer::enhance(ConstImageView frame, std::chrono::milliseconds timeout) {
  record(frame);
  HostImage out(msrcr_->output_desc());
  device_.download(*stream_, *dst_, out.view());
  stream_->finish(timeout);
  return out;
}

const DeviceImage& FrameEnhancer::enhance_on_device(ConstImageView frame, std::chrono::milliseconds timeout) {
  record(frame);
  stream_->finish(timeout);
  return *dst_;
}

const DeviceImage& FrameEnhancer::last_on_device() const {
  if (!dst_) throw Error(ErrorKind::invalid_argument, "the enhancer has not enhanced a frame yet");
  return *dst_;
}

HostImage FrameEnhancer::download_last(std::chrono::milliseconds timeout) {
  HostImage out(last_on_device().desc());
  device_.download(*stream_, *dst_, out.view());
  stream_->finish(timeout);
  return out;
}

std::vector<DispatchTiming> FrameEnhancer::last_timings() const { return stream_->timings(); }

}  // namespace aquavis
