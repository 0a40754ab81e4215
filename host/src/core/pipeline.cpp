#include "aquavis/pipeline.hpp"

#include <chrono>
#include <cmath>
#include <string>

#include "aquavis/error.hpp"
#include "aquavis/param_ranges.hpp"
#include "aquavis/stereo_depth.hpp"

namespace aquavis {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

PipelineParams::PipelineParams() = default;

void validate(const PipelineParams& p) {
  if (p.enhance) validate(p.msrcr);
  validate(p.detect);
  validate(p.track);
  if (p.tracker == TrackerKind::siam) validate(effective_siam(p));
  if (p.tracker == TrackerKind::nano) validate(effective_nano(p));
  check_param_range("pipeline", double(p.detect_every), "detect.every", "detect_every");
  check_param_range("pipeline", double(p.wake_frames), "wake.frames", "wake_frames");
  check_param_range("pipeline", double(p.wake_area), "wake.area", "wake_area");
  check_param_range("pipeline", double(p.verify_frames), "track.verify_frames", "verify_frames");
  guidance_for(Box{0, 0, 1, 1}, 1, 1, p.guidance);  // throws on a bad set-point or dead band
  validate(p.stereo);
  check_param_range("pipeline", double(p.stereo_every), "stereo.every", "stereo_every");
  for (const double v : p.altimeter_region) check_param_range("pipeline", v, "stereo.altimeter_region", "altimeter_region");
  const auto [x, y, w, h] = p.altimeter_region;
  if (!(w > 0 && h > 0 && x + w <= 1 && y + h <= 1))
    throw Error(ErrorKind::invalid_argument, "pipeline: altimeter_region (x, y, w, h) must have w, h > 0 and lie inside the frame "
                                             "(x + w <= 1, y + h <= 1)");
}

Box altimeter_box(const PipelineParams& p, int width, int height) {
  const auto [x, y, w, h] = p.altimeter_region;
  return Box{x * width, y * height, w * width, h * height};
}

std::string_view to_string(PipelineMode mode) { return mode == PipelineMode::detect ? "detect" : "track"; }

Pipeline::Pipeline(Device& device, PipelineParams params) : device_(device), params_(std::move(params)) {
  validate(params_);
  if (params_.enhance) enhancer_ = std::make_unique<FrameEnhancer>(device_, params_.msrcr);
  detector_ = std::make_unique<Detector>(device_, params_.detect);
  tracker_ = make_tracker(device_, params_);
  tracker_name_ = tracker_->describe();
}

SiamParams effective_siam(const PipelineParams& params) {
  SiamParams s = params.siam;
  s.kalman = params.track.kalman;
  s.process_noise = params.track.process_noise;
  s.measurement_noise = params.track.measurement_noise;
  s.still_step_rate = params.track.still_step_rate;
  s.max_predicted = params.track.max_predicted;
  return s;
}

NanoParams effective_nano(const PipelineParams& params) {
  NanoParams n = params.nano;
  n.max_predicted = params.track.max_predicted;
  return n;
}

std::unique_ptr<Tracker> make_tracker(Device& device, const PipelineParams& params) {
  switch (params.tracker) {
    case TrackerKind::fct: return make_fct_tracker(device, params.track);
    case TrackerKind::siam: return make_siam_tracker(device, effective_siam(params));
    case TrackerKind::nano: return make_nano_tracker(device, effective_nano(params));
  }
  throw Error(ErrorKind::invalid_argument, "pipeline: unknown tracker kind " + std::to_string(int(params.tracker)));
}

void Pipeline::set_roi(ConstImageView roi) { detector_->set_roi(roi); }

Pipeline::~Pipeline() = default;

TrackerFrame Pipeline::upload(ConstImageView frame, PipelineFrame& out) {
  enhanced_on_device_ = false;
  if (enhancer_) {
    const auto t0 = std::chrono::steady_clock::now();
    ConstImageView host{};
    // The siam tracker reads host pixels: in track mode they come back in the enhancer's submission
    // rather than in one of the tracker's own.
    if (mode_ == PipelineMode::track && tracker_->uses_host_pixels()) {
      enhanced_ = enhancer_->enhance(frame);
      enhanced_current_ = true;
      host = enhanced_.view();
    } else {
      enhancer_->enhance_on_device(frame);
    }
    enhanced_on_device_ = true;
    keep_timings(enhancer_->last_timings());
    out.enhance_ms = ms_since(t0);
    return TrackerFrame(enhancer_->last_on_device(), host);
  }
  check_view(frame, "frame");
  if (!raw_) {
    raw_ = device_.create_image(frame.desc);
    stream_ = device_.create_stream();
  } else if (!(frame.desc == raw_->desc())) {
    throw Error(ErrorKind::invalid_argument, "frame is " + to_string(frame.desc) + " but the first frame was " + to_string(raw_->desc()));
  }
  device_.upload(*stream_, frame, *raw_);
  stream_->finish();
  keep_timings(stream_->timings());
  return TrackerFrame(*raw_, frame);
}

void Pipeline::keep_timings(const std::vector<DispatchTiming>& t) { timings_.insert(timings_.end(), t.begin(), t.end()); }

const HostImage& Pipeline::last_enhanced() const {
  if (enhanced_on_device_ && !enhanced_current_) {
    enhanced_ = enhancer_->download_last();
    enhanced_current_ = true;
  }
  return enhanced_;
}

void Pipeline::set_stereo(const std::array<double, 16>& q) {
  for (const double v : q)
    if (!std::isfinite(v)) throw Error(ErrorKind::invalid_argument, "pipeline: the stereo reprojection matrix Q is not finite");
  stereo_q_ = q;
}

PipelineFrame Pipeline::process(ConstImageView frame, double t) { return process_frame(frame, nullptr, t); }

PipelineFrame Pipeline::process(ConstImageView left, ConstImageView right, double t) {
  if (!stereo_q_) throw Error(ErrorKind::invalid_argument, "pipeline: a stereo pair needs set_stereo(Q) first");
  check_view(right, "right frame");
  if (!(right.desc == left.desc))
    throw Error(ErrorKind::invalid_argument, "the right frame is " + to_string(right.desc) + " but the left is " + to_string(left.desc));
  return process_frame(left, &right, t);
}

void Pipeline::measure_depth(ConstImageView left, ConstImageView right, PipelineFrame& out) {
  const auto t0 = std::chrono::steady_clock::now();
  const int w = left.desc.width, h = left.desc.height;
  if (!stereo_depth_ || stereo_depth_->width() != w || stereo_depth_->height() != h)
    stereo_depth_ = std::make_unique<StereoDepth>(device_, w, h, params_.stereo);
  const HostImage disparity = stereo_depth_->disparity(left, right);
  const std::array<double, 16>& q = *stereo_q_;
  out.stereo = true;
  for (const auto& reg : out.regions) out.region_ranges.push_back(depth_in_box(disparity.view(), q, reg.box));
  if (out.track && out.track->state != TrackState::lost) out.track_range = depth_in_box(disparity.view(), q, out.track->box);
  out.altitude = depth_in_box(disparity.view(), q, altimeter_box(params_, w, h));
  out.stereo_ms = ms_since(t0);
}

PipelineFrame Pipeline::process_frame(ConstImageView frame, const ConstImageView* right, double t) {
  const auto start = std::chrono::steady_clock::now();
  PipelineFrame out;
  out.index = index_++;
  out.t = t;
  out.mode = mode_;
  timings_.clear();
  enhanced_current_ = false;
  const TrackerFrame view = upload(frame, out);
  // Both modes run the detector (tracking: to verify the track); its time and regions go into `out`.
  auto detect = [&]() -> const Detection& {
    const auto t0 = std::chrono::steady_clock::now();
    detection_ = detector_->detect(view.image);
    keep_timings(detector_->last_timings());
    out.detect_ms = ms_since(t0);
    out.detected = true;
    out.regions = detection_.regions;
    return detection_;
  };
  if (mode_ == PipelineMode::detect) {
    if (detect_count_++ % params_.detect_every == 0) {
      const Detection& d = detect();
      streak_ = d.target && d.target->area >= params_.wake_area ? streak_ + 1 : 0;
      if (streak_ >= params_.wake_frames) {  // wake up: track from the detected box on this frame
        const auto t1 = std::chrono::steady_clock::now();
        out.track = tracker_->init(view, d.target->box);
        out.tracker = tracker_name_;
        keep_timings(tracker_->last_timings());
        out.track_ms = ms_since(t1);
        mode_ = PipelineMode::track;
        streak_ = 0;
        unconfirmed_ = 0;
      }
    }
  } else {
    const auto t0 = std::chrono::steady_clock::now();
    out.track = tracker_->update(view);
    out.tracker = tracker_name_;
    keep_timings(tracker_->last_timings());
    out.track_ms = ms_since(t0);
    bool confirmed = true;
    if (params_.verify_frames > 0) {
      const Detection& d = detect();
      confirmed = false;
      for (const auto& r : d.regions) confirmed = confirmed || iou(r.box, out.track->box) > 0.1;
      unconfirmed_ = confirmed ? 0 : unconfirmed_ + 1;
    }
    if (out.track->state == TrackState::lost || unconfirmed_ >= std::max(1, params_.verify_frames)) {
      // Back to the idle mode; the background has not been watched while tracking, so learn it again.
      mode_ = PipelineMode::detect;
      detect_count_ = 0;
      detector_->model().restart_learning();
    }
  }
  if (right && stereo_count_++ % params_.stereo_every == 0) {
    measure_depth(frame, *right, out);
    held_range_.reset();
    // A median of zero or less is a point at or behind the camera (a wrong Q): no range to steer by.
    if (out.track_range && out.track_range->median > 0) held_range_ = out.track_range->median;
  }
  if (out.track && out.track->state != TrackState::lost)
    out.guidance = guidance_for(out.track->box, frame.desc.width, frame.desc.height, params_.guidance, held_range_);
  if (mode_ == PipelineMode::detect) held_range_.reset();  // the track ended (or none began): its range goes with it
  out.total_ms = ms_since(start);
  return out;
}

}  // namespace aquavis
