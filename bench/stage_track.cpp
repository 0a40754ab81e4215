// Stage "track": one frame of the FCT tracker -- upload, integral image, coarse-to-fine search, training
// features on the device, the classifier update on the host -- and of the siam tracker (search-crop
// features and both correlations on the device, proposal selection on the host; impl <backend>_siam)
// on every device, and of the nano tracker (NanoTrack v2) with its default engine, impl <backend>_nano:
// aquavis's kernels on the device (path 2); and, impl cpu_nano_opencv where the build has OpenCV DNN, its
// networks through OpenCV DNN on the host CPU (path 1). Beside OpenCV's TrackerMIL
// (FCT's closest relative, the anchor), TrackerKCF and TrackerCSRT updating on the same frames in the
// same run. The frames are the synthetic underwater scene (grey), the target its fish, started from the
// true box. Device, upload and download times come from Tracker::last_timings (GPU-API backends); the
// frames are host frames, so each includes its upload.
#include <fmt/format.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/tracking.hpp>
#include <opencv2/video/tracking.hpp>

#include "aquavis/tracker.hpp"
#include "stages.hpp"

namespace aquavis::bench {
namespace {

constexpr const char* kStage = "track";

// OpenCV 4.6's TrackerMIL never returns from init() on frames this small (measured: 64x48 hung in its
// sampler; 72x54 and larger run), so its row is skipped below this size.
constexpr int kMilMinWidth = 72, kMilMinHeight = 54;

struct OpenCvTracker {
  const char* impl;
  cv::Ptr<cv::Tracker> (*make)();
  // KCF's default features (colour names) throw on one-channel frames in OpenCV 4.6 (so do its GRAY-only
  // settings): it gets the same grey pixels as three channels, converted once before timing.
  bool three_channels = false;
};
const OpenCvTracker kAnchors[] = {
    {"opencv_mil", [] { return cv::Ptr<cv::Tracker>(cv::TrackerMIL::create()); }},
    {"opencv_kcf", [] { return cv::Ptr<cv::Tracker>(cv::TrackerKCF::create()); }, true},
    {"opencv_csrt", [] { return cv::Ptr<cv::Tracker>(cv::TrackerCSRT::create()); }},
};

cv::Rect to_rect(const Box& b) { return {int(b.x), int(b.y), int(b.w), int(b.h)}; }

enum class Kind { fct, siam, nano };

DeviceJobMaker tracker_job(std::shared_ptr<const std::vector<cv::Mat>> frames, Box box, Kind kind,
                           NanoEngine engine = NanoEngine::automatic) {
  return [frames, box, kind, engine](Device& device) -> std::unique_ptr<FrameJob> {
    const cv::Mat& f0 = frames->front();
    const ImageDesc desc{f0.cols, f0.rows, 1, PixelFormat::u8};
    auto view = [frames, desc](std::size_t i) {
      const cv::Mat& f = (*frames)[SceneFrames::ping_pong(i, frames->size())];
      return ConstImageView{f.ptr<std::uint8_t>(0), desc, std::size_t(f.step)};
    };
    NanoParams nano;
    nano.engine = engine;
    std::shared_ptr<Tracker> tracker = kind == Kind::fct    ? make_fct_tracker(device, FctParams{})
                                       : kind == Kind::siam ? make_siam_tracker(device, SiamParams{})
                                                            : make_nano_tracker(device, nano);
    tracker->init(view(0), box);
    return lambda_job([tracker, view, t = std::size_t(1)]() mutable { tracker->update(view(t++)); },
                      [tracker] { return tracker->last_timings(); });
  };
}

std::vector<BenchRow> run(const StageContext& ctx) {
  std::vector<BenchRow> rows;
  for (const auto& [width, height] : ctx.options.sizes) {
    const auto& frames = ctx.frames.get(width, height, 1);
    const Box box = SceneFrames::target_box(width, height, 0);
    if (ctx.options.include_anchor)
      for (const auto& anchor : kAnchors) {
        if (std::string_view(anchor.impl) == "opencv_mil" && (width < kMilMinWidth || height < kMilMinHeight)) {
          ctx.say(fmt::format("{} {}x{}: skipped opencv_mil: OpenCV's TrackerMIL hangs on frames below {}x{}", kStage,
                              width, height, kMilMinWidth, kMilMinHeight));
          continue;
        }
        add_row(ctx, rows, make_row(kStage, anchor.impl, opencv_cpu_device(), false, width, height, "grey"), [&] {
          auto input = std::make_shared<std::vector<cv::Mat>>(frames);
          if (anchor.three_channels)
            for (auto& f : *input) cv::cvtColor(f, f, cv::COLOR_GRAY2BGR);
          auto tracker = anchor.make();
          tracker->init((*input)[0], to_rect(box));
          return lambda_job([tracker, input, t = std::size_t(1), r = cv::Rect()]() mutable {
            tracker->update((*input)[SceneFrames::ping_pong(t++, input->size())], r);
          });
        });
      }
    auto shared = std::shared_ptr<const std::vector<cv::Mat>>(&frames, [](const std::vector<cv::Mat>*) {});
    add_device_rows(ctx, rows, kStage, width, height, "grey", tracker_job(shared, box, Kind::fct), "_fct");
    add_device_rows(ctx, rows, kStage, width, height, "grey", tracker_job(shared, box, Kind::siam), "_siam");
    add_device_rows(ctx, rows, kStage, width, height, "grey", tracker_job(shared, box, Kind::nano), "_nano");
#if AQUAVIS_HAS_DNN
    for (const auto& target : ctx.devices)
      if (target.device->info().backend == Backend::cpu)
        add_row(ctx, rows, device_row(kStage, target, width, height, "grey", "_nano_opencv"),
                [&] { return tracker_job(shared, box, Kind::nano, NanoEngine::opencv)(*target.device); });
#endif
  }
  return rows;
}

SetupJob setup(const BenchOptions&, int width, int height) {
  SceneFrames scene;
  auto frames = std::make_shared<const std::vector<cv::Mat>>(scene.get(width, height, 1));
  return {"grey", tracker_job(frames, SceneFrames::target_box(width, height, 0), Kind::fct)};
}

}  // namespace

StageEntry track_stage() { return {kStage, "opencv_mil", &run, &setup}; }

}  // namespace aquavis::bench
