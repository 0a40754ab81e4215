#include "aquavis/detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "aquavis/error.hpp"
#include "aquavis/param_ranges.hpp"
#include "aquavis/reference/downscale.hpp"
#include "region_constants.h"
#include "aquavis/ops/background_model.hpp"
#include "aquavis/ops/downscale.hpp"
#include "aquavis/ops/mask_regions.hpp"

namespace aquavis {

void validate(const DetectorParams& p) {
  validate(p.background);
  validate(p.regions);
  check_param_range("detector", p.downscale, "detect.downscale", "downscale", ", got " + std::to_string(p.downscale));
  check_param_range("detector", p.global_change_fraction, "detect.global_change_fraction", "global change fraction",
                    ", got " + std::to_string(p.global_change_fraction));
}

Detector::Detector(Device& device, DetectorParams params) : device_(device), params_(std::move(params)) {
  validate(params_);
  stream_ = device_.create_stream();
}

void Detector::plan(const ImageDesc& frame) {
  frame_desc_ = frame;
  const ImageDesc reduced = reference::downscaled_desc(frame, params_.downscale);
  const ImageDesc mask{reduced.width, reduced.height, 1, PixelFormat::u8};
  if (params_.downscale > 1) {
    downscale_ = make_downscale(device_, frame, params_.downscale);
    reduced_ = device_.create_image(reduced);
  }
  model_ = make_background_model(device_, params_.background, reduced);
  // min_area counts full-frame pixels; a mask pixel stands for downscale^2 of them.
  RegionParams regions = params_.regions;
  const std::int64_t block = std::int64_t(params_.downscale) * params_.downscale;
  regions.min_area = std::max<std::int64_t>(1, (regions.min_area + block - 1) / block);
  regions_ = make_mask_regions(device_, regions, mask);
  mask_ = device_.create_image(mask);
  roi_pixels_ = std::int64_t(mask.pixels());
}

void Detector::set_roi(ConstImageView roi) {
  check_view(roi, "region of interest");
  if (roi.desc.channels != 1 || roi.desc.format != PixelFormat::u8)
    throw Error(ErrorKind::invalid_argument, "the region of interest must be a one-channel 8-bit mask, got " + to_string(roi.desc));
  if (!model_) {  // the frame size is not known yet: kept until the first frame
    pending_roi_ = HostImage(roi.desc);
    for (int y = 0; y < roi.desc.height; ++y) std::copy_n(roi.row(y), roi.desc.width, pending_roi_.view().row(y));
    return;
  }
  const ImageDesc full{frame_desc_.width, frame_desc_.height, 1, PixelFormat::u8};
  if (!(roi.desc == full))
    throw Error(ErrorKind::invalid_argument, "the region of interest is " + to_string(roi.desc) + " but the frames are " + to_string(full));
  // At a reduced resolution a block is inside when at least half of its pixels are.
  HostImage reduced(mask_->desc());
  reference::downscale_area(roi, params_.downscale, reduced.view());
  roi_pixels_ = 0;
  for (int y = 0; y < reduced.desc.height; ++y)
    for (int x = 0; x < reduced.desc.width; ++x) {
      std::uint8_t& v = reduced.view().row(y)[x];
      v = v >= 128 ? 255 : 0;
      roi_pixels_ += v == 255;
    }
  if (!roi_) roi_ = device_.create_image(mask_->desc());
  device_.upload(*stream_, reduced.view(), *roi_);
}

void Detector::prepare(const ImageDesc& frame) {
  if (!model_) {
    plan(frame);
    if (pending_roi_.desc.width > 0) {
      const HostImage roi = std::move(pending_roi_);
      pending_roi_ = HostImage();
      set_roi(roi.view());
    }
  } else if (!(frame == frame_desc_)) {
    throw Error(ErrorKind::invalid_argument, "frame is " + to_string(frame) + " but the first frame was " + to_string(frame_desc_));
  }
}

Detection Detector::detect(ConstImageView frame) {
  check_view(frame, "frame");
  prepare(frame.desc);
  if (!frame_) frame_ = device_.create_image(frame.desc);
  device_.upload(*stream_, frame, *frame_);  // submitted with the detection below
  return detect(*frame_);
}

Detection Detector::detect(const DeviceImage& frame) {
  prepare(frame.desc());
  Detection d;
  d.scale = params_.downscale;
  const DeviceImage* model_input = &frame;
  if (downscale_) {
    downscale_->enqueue(*stream_, frame, *reduced_);
    model_input = reduced_.get();
  }
  model_->enqueue(*stream_, *model_input, *mask_);
  regions_->enqueue(*stream_, *mask_, roi_.get());
  if (params_.download_mask) {
    d.mask = HostImage(mask_->desc());
    device_.download(*stream_, *mask_, d.mask.view());
  }
  stream_->finish();
  timings_ = stream_->timings();  // (a rare larger region download in collect() is not in them)
  RegionList found = regions_->collect(*stream_);

  d.foreground_fraction = roi_pixels_ > 0 ? double(found.foreground_pixels) / double(roi_pixels_) : 0.0;
  if (d.foreground_fraction > params_.global_change_fraction) {
    d.global_change = true;
    model_->restart_learning();
    previous_target_.reset();
    return d;
  }
  const double s = params_.downscale;
  for (auto& r : found.regions) {  // to full-frame coordinates: a mask pixel covers s x s frame pixels
    if (params_.downscale == 1) break;  // (and at scale 1 the reference's centroids, bit for bit)
    r.area *= std::int64_t(params_.downscale) * params_.downscale;
    r.box = {r.box.x * s, r.box.y * s, r.box.w * s, r.box.h * s};
    r.cx = (r.cx + 0.5) * s - 0.5;
    r.cy = (r.cy + 0.5) * s - 0.5;
  }
  d.regions = std::move(found.regions);
  choose_target(d, frame_desc_);
  return d;
}

HostImage full_frame_mask(const Detection& d, const ImageDesc& frame) {
  HostImage full(ImageDesc{frame.width, frame.height, 1, PixelFormat::u8});
  const int s = d.scale;
  for (int y = 0; y < d.mask.desc.height * s && y < frame.height; ++y) {
    const std::uint8_t* src = d.mask.view().row(y / s);
    std::uint8_t* dst = full.view().row(y);
    for (int x = 0; x < d.mask.desc.width * s && x < frame.width; ++x) dst[x] = src[x / s];
  }
  return full;
}

void Detector::choose_target(Detection& d, const ImageDesc& frame) {
  const reference::Region* chosen = reference::largest_region(d.regions);
  auto nearest = [&](double x, double y) {
    const reference::Region* best = nullptr;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (const auto& r : d.regions) {
      const double d2 = (r.cx - x) * (r.cx - x) + (r.cy - y) * (r.cy - y);
      if (d2 < best_d2) best = &r, best_d2 = d2;  // ties: the lowest label
    }
    return best;
  };
  if (params_.target == TargetRule::nearest_center)
    chosen = nearest((frame.width - 1) / 2.0, (frame.height - 1) / 2.0);
  else if (params_.target == TargetRule::nearest_previous && previous_target_)
    chosen = nearest(previous_target_->cx, previous_target_->cy);
  if (chosen) d.target = *chosen;
  previous_target_ = d.target;
}

}  // namespace aquavis
