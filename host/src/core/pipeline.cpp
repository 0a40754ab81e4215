#include "aquavis/pipeline.hpp"

#include <chrono>
#include <string>

#include "aquavis/error.hpp"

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
  if (p.detect_every < 1) throw Error(ErrorKind::invalid_argument, "pipeline: detect_every must be >= 1");
  if (p.wake_frames < 1) throw Error(ErrorKind::invalid_argument, "pipeline: wake_frames must be >= 1");
  if (p.wake_area < 1) throw Error(ErrorKind::invalid_argument, "pipeline: wake_area must be >= 1");
  if (p.verify_frames < 0) throw Error(ErrorKind::invalid_argument, "pipeline: verify_frames must be >= 0");
  guidance_for(Box{0, 0, 1, 1}, 1, 1, p.guidance);  // throws on a bad set-point or dead band
}

std::string_view to_string(PipelineMode mode) { return mode == PipelineMode::detect ? "detect" : "track"; }

Pipeline::Pipeline(Device& device, PipelineParams params) : device_(device), params_(std::move(params)) {
  validate(params_);
  if (params_.enhance) enhancer_ = std::make_unique<FrameEnhancer>(device_, params_.msrcr);
  detector_ = std::make_unique<Detector>(device_, params_.detect);
  tracker_ = make_tracker(device_, params_);
}

SiamParams effective_siam(const PipelineParams& params) {
  SiamParams s = params.siam;
  s.kalman = params.track.kalman;
  s.process_noise = params.track.process_noise;
  s.measurement_noise = params.track.measurement_noise;
  s.max_predicted = params.track.max_predicted;
  return s;
}

std::unique_ptr<Tracker> make_tracker(Device& device, const PipelineParams& params) {
  switch (params.tracker) {
    case TrackerKind::fct: return make_fct_tracker(device, params.track);
    case TrackerKind::siam: return make_siam_tracker(device, effective_siam(params));
  }
  throw Error(ErrorKind::invalid_argument, "pipeline: unknown tracker kind " + std::to_string(int(params.tracker)));
}

void Pipeline::set_roi(ConstImageView roi) { detector_->set_roi(roi); }

Pipeline::~Pipeline() = default;

PipelineFrame Pipeline::process(ConstImageView frame, double t) {
  const auto start = std::chrono::steady_clock::now();
  PipelineFrame out;
  out.index = index_++;
  out.t = t;
  out.mode = mode_;
  ConstImageView view = frame;
  if (enhancer_) {
    const auto t0 = std::chrono::steady_clock::now();
    enhanced_ = enhancer_->enhance(frame);
    view = enhanced_.view();
    out.enhance_ms = ms_since(t0);
  }
  // Both modes run the detector (tracking: to verify the track); its time and regions go into `out`.
  auto detect = [&]() -> const Detection& {
    const auto t0 = std::chrono::steady_clock::now();
    detection_ = detector_->detect(view);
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
        out.track_ms = ms_since(t1);
        mode_ = PipelineMode::track;
        streak_ = 0;
        unconfirmed_ = 0;
      }
    }
  } else {
    const auto t0 = std::chrono::steady_clock::now();
    out.track = tracker_->update(view);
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
  if (out.track && out.track->state != TrackState::lost)
    out.guidance = guidance_for(out.track->box, frame.desc.width, frame.desc.height, params_.guidance);
  out.total_ms = ms_since(start);
  return out;
}

}  // namespace aquavis
