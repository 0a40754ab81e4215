// Stage "pipeline": end-to-end frames of aquavis::Pipeline on the synthetic scene (colour), per device and
// size, in its two modes:
//   enhance+detect  the idle mode: MSRCR, then detection at half resolution; the tracker never wakes
//                   (wake_area above the frame's area);
//   enhance+track   the pipeline after it woke on the fish, with FCT (the fast choice; the default tracker is
//                   nano): MSRCR, FCT, and the detector that
//                   verifies the track. Only frames processed in track mode are timed: when the track is
//                   lost, the frames until it wakes again run untimed.
// Beside them the same job written with OpenCV ("opencv_pipeline", the anchor): the float-GaussianBlur
// MSRCR, INTER_AREA halving, bgsegm MOG (K = 4), morphologyEx opening, connectedComponentsWithStats, and
// for track TrackerMIL on the enhanced frame before that detection. Rows carry the pipeline's own
// per-stage wall times as steps (enhance, detect, track), and device, upload and download times from
// Pipeline::last_timings (every submission of the frame; GPU-API backends).
#include <fmt/format.h>

#include <algorithm>
#include <limits>

#include <opencv2/bgsegm.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "aquavis/error.hpp"
#include "aquavis/pipeline.hpp"
#include "anchor_msrcr.hpp"
#include "stages.hpp"

namespace aquavis::bench {
namespace {

constexpr const char* kStage = "pipeline";
constexpr const char* kAnchor = "opencv_pipeline";
constexpr const char* kDetectVariant = "enhance+detect";
constexpr const char* kTrackVariant = "enhance+track";
constexpr double kSceneFps = 15.0;
constexpr int kMilMinWidth = 72, kMilMinHeight = 54;  // see stage_track.cpp

using Frames = std::shared_ptr<const std::vector<cv::Mat>>;

class PipelineJob final : public FrameJob {
 public:
  PipelineJob(Device& device, const MsrcrParams& msrcr, Frames frames, bool track)
      : frames_(std::move(frames)), track_(track) {
    const cv::Mat& f0 = frames_->front();
    desc_ = ImageDesc{f0.cols, f0.rows, 3, PixelFormat::u8};
    PipelineParams params;
    params.msrcr = msrcr;
    // FCT, the fast choice: the issue-6 pipeline targets (enhance+track >= 300 fps) are FCT's.
    params.tracker = TrackerKind::fct;
    // The default wake area is for 320x240; the same share of the frame at every size (the fish scales).
    params.wake_area = std::max<std::int64_t>(4, params.wake_area * f0.cols * f0.rows / (320 * 240));
    if (!track) params.wake_area = std::numeric_limits<std::int64_t>::max();  // the tracker stays asleep
    pipeline_ = std::make_unique<Pipeline>(device, params);
    if (track) wake();
  }
  void prepare() override {
    if (track_ && pipeline_->mode() != PipelineMode::track) wake();
  }
  void frame() override { last_ = process(); }
  std::vector<DispatchTiming> timings() const override { return pipeline_->last_timings(); }
  std::vector<StepTime> parts() const override {
    std::vector<StepTime> p{{"enhance", last_.enhance_ms}, {"detect", last_.detect_ms}};
    if (track_) p.push_back({"track", last_.track_ms});
    return p;
  }

 private:
  PipelineFrame process() {
    const cv::Mat& f = (*frames_)[SceneFrames::ping_pong(t_, frames_->size())];
    const double t = double(t_++) / kSceneFps;
    return pipeline_->process(ConstImageView{f.ptr<std::uint8_t>(0), desc_, std::size_t(f.step)}, t);
  }
  // Untimed detection frames until the pipeline tracks again.
  void wake() {
    const std::size_t limit = 2 * frames_->size();  // it wakes within ~15 frames where the fish is detectable
    for (std::size_t i = 0; i < limit && pipeline_->mode() != PipelineMode::track; ++i) process();
    if (pipeline_->mode() != PipelineMode::track)
      throw Error(ErrorKind::invalid_argument,
                  fmt::format("pipeline: the tracker did not wake on the synthetic scene within {} frames", limit));
  }

  Frames frames_;
  bool track_;
  ImageDesc desc_{};
  std::unique_ptr<Pipeline> pipeline_;
  PipelineFrame last_;
  std::size_t t_ = 0;
};

DeviceJobMaker pipeline_job(const MsrcrParams& msrcr, Frames frames, bool track) {
  return [msrcr, frames, track](Device& device) { return std::make_unique<PipelineJob>(device, msrcr, frames, track); };
}

// The same job with OpenCV, on the CPU.
class OpenCvPipelineJob final : public FrameJob {
 public:
  OpenCvPipelineJob(const MsrcrParams& msrcr, const std::vector<cv::Mat>& frames, bool track)
      : frames_(frames), msrcr_(msrcr, frames.front().cols, frames.front().rows), track_(track) {
    kernel_ = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
    model_ = cv::bgsegm::createBackgroundSubtractorMOG(200, 4);
    if (track_) {
      msrcr_.run(frames_[0], enhanced_);
      const Box b = SceneFrames::target_box(frames_[0].cols, frames_[0].rows, 0);
      tracker_ = cv::TrackerMIL::create();
      tracker_->init(enhanced_, cv::Rect(int(b.x), int(b.y), int(b.w), int(b.h)));
    }
  }
  void frame() override {
    msrcr_.run(frames_[SceneFrames::ping_pong(t_++, frames_.size())], enhanced_);
    if (track_) tracker_->update(enhanced_, box_);
    cv::resize(enhanced_, reduced_, cv::Size(enhanced_.cols / 2, enhanced_.rows / 2), 0, 0, cv::INTER_AREA);
    model_->apply(reduced_, mask_);
    cv::morphologyEx(mask_, mask_, cv::MORPH_OPEN, kernel_);
    cv::connectedComponentsWithStats(mask_, labels_, stats_, centroids_, 8);
  }

 private:
  const std::vector<cv::Mat>& frames_;
  AnchorMsrcr msrcr_;
  bool track_;
  cv::Mat enhanced_, reduced_, mask_, kernel_, labels_, stats_, centroids_;
  cv::Ptr<cv::BackgroundSubtractor> model_;
  cv::Ptr<cv::Tracker> tracker_;
  cv::Rect box_;
  std::size_t t_ = 1;
};

std::vector<BenchRow> run(const StageContext& ctx) {
  std::vector<BenchRow> rows;
  for (const auto& [width, height] : ctx.options.sizes) {
    const auto& frames = ctx.frames.get(width, height, 3);
    auto shared = Frames(&frames, [](const std::vector<cv::Mat>*) {});  // the cache keeps them for the run
    for (bool track : {false, true}) {
      const char* variant = track ? kTrackVariant : kDetectVariant;
      if (ctx.options.include_anchor) {
        if (track && (width < kMilMinWidth || height < kMilMinHeight))
          ctx.say(fmt::format("{} {}x{} {}: skipped {}: OpenCV's TrackerMIL hangs on frames below {}x{}", kStage, width,
                              height, variant, kAnchor, kMilMinWidth, kMilMinHeight));
        else
          add_row(ctx, rows, make_row(kStage, kAnchor, opencv_cpu_device(), false, width, height, variant),
                  [&] { return std::make_unique<OpenCvPipelineJob>(ctx.options.msrcr, frames, track); });
      }
      add_device_rows(ctx, rows, kStage, width, height, variant, pipeline_job(ctx.options.msrcr, shared, track));
    }
  }
  return rows;
}

// Creation of every stage's kernels: construction, detection frames until the tracker wakes, one frame.
SetupJob setup(const BenchOptions& options, int width, int height) {
  SceneFrames scene;
  auto frames = std::make_shared<const std::vector<cv::Mat>>(scene.get(width, height, 3));
  return {kTrackVariant, pipeline_job(options.msrcr, frames, true)};
}

}  // namespace

StageEntry pipeline_stage() { return {kStage, kAnchor, &run, &setup}; }

}  // namespace aquavis::bench
