// Stage "track": one frame of the FCT tracker -- upload, integral image, coarse-to-fine search, training
// features on the device, the classifier update on the host -- every device, beside OpenCV's TrackerMIL
// (FCT's closest relative, the anchor) and TrackerCSRT updating on the same frames in the same run. The
// frames are the synthetic underwater scene (grey), the target its fish, started from the true box.
#include <fmt/format.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/tracking.hpp>
#include <opencv2/video/tracking.hpp>

#include "aquavis/error.hpp"
#include "aquavis/synthetic_scene.hpp"
#include "aquavis/tracker.hpp"
#include "anchor_background.hpp"
#include "measure.hpp"
#include "stages.hpp"

namespace aquavis::bench {
namespace {

constexpr const char* kStage = "track";

Box start_box(int width, int height) {
  SyntheticSceneParams sp;
  sp.width = width;
  sp.height = height;
  return SyntheticScene(sp).target_box(0);
}

BenchRow bench_opencv(const StageContext& ctx, const std::vector<cv::Mat>& frames, const Box& box, const std::string& impl,
                      const std::function<cv::Ptr<cv::Tracker>()>& make) {
  const int w = frames[0].cols, h = frames[0].rows;
  BenchRow row = make_row(kStage, impl, fmt::format("OpenCV {} CPU, {} threads", CV_VERSION, cv::getNumThreads()), false, w, h);
  row.variant = "grey";
  cv::Ptr<cv::Tracker> tracker;
  cv::Rect r;
  std::size_t t = 1;
  const double setup = time_ms([&] {
    tracker = make();
    tracker->init(frames[0], cv::Rect(int(box.x), int(box.y), int(box.w), int(box.h)));
  });
  fill_row(row, time_frames(LoopSettings::from(ctx.options), [&] { tracker->update(frames[t++ % frames.size()], r); }), setup);
  return row;
}

BenchRow bench_device(const StageContext& ctx, const BenchDevice& target, const std::vector<cv::Mat>& frames, const Box& box) {
  const int w = frames[0].cols, h = frames[0].rows;
  BenchRow row = make_row(kStage, std::string(to_string(target.info.backend)) + "_fct", target.info.name, target.info.software, w, h);
  row.variant = "grey";
  const ImageDesc desc{w, h, 1, PixelFormat::u8};
  auto view = [&](std::size_t i) {
    const cv::Mat& f = frames[i % frames.size()];
    return ConstImageView{f.ptr<std::uint8_t>(0), desc, std::size_t(f.step)};
  };
  std::unique_ptr<Tracker> tracker;
  std::size_t t = 1;
  const double setup = time_ms([&] {
    tracker = make_fct_tracker(*target.device, FctParams{});
    tracker->init(view(0), box);
  });
  fill_row(row, time_frames(LoopSettings::from(ctx.options), [&] { tracker->update(view(t++)); }), setup);
  return row;
}

}  // namespace

std::vector<BenchRow> run_track(const StageContext& ctx) {
  std::vector<BenchRow> rows;
  for (const auto& [width, height] : ctx.options.sizes) {
    const auto frames = background_frames(width, height, 1);
    const Box box = start_box(width, height);
    const std::string what = fmt::format("{} {}x{} grey", kStage, width, height);
    if (ctx.options.include_anchor) {
      ctx.say(what + ": OpenCV TrackerMIL and TrackerCSRT");
      rows.push_back(bench_opencv(ctx, frames, box, "opencv_mil", [] { return cv::TrackerMIL::create(); }));
      rows.push_back(bench_opencv(ctx, frames, box, "opencv_csrt", [] { return cv::TrackerCSRT::create(); }));
    }
    for (const auto& target : ctx.devices) {
      ctx.say(what + ": " + describe(target.info));
      try {
        rows.push_back(bench_device(ctx, target, frames, box));
      } catch (const Error& e) {
        ctx.say(what + ": skipped " + target.info.name + ": " + e.what());
      }
    }
  }
  return rows;
}

}  // namespace aquavis::bench
