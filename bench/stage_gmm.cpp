// Stage "gmm": the per-pixel Gaussian-mixture update alone (K = 4, grey), every device, beside OpenCV's
// bgsegm MOG (K = 4, the anchor) and MOG2 on the same frames. Frames cycle through 32 frames of the
// built-in synthetic underwater scene, so the model keeps matching, replacing and sorting components.
#include <fmt/format.h>

#include <opencv2/bgsegm.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include "aquavis/error.hpp"
#include "aquavis/synthetic_scene.hpp"
#include "measure.hpp"
#include "stages.hpp"

namespace aquavis::bench {
namespace {

constexpr const char* kStage = "gmm";
constexpr int kFrames = 32;

std::vector<cv::Mat> scene_frames(int width, int height) {
  SyntheticSceneParams sp;
  sp.width = width;
  sp.height = height;
  const SyntheticScene scene(sp);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < kFrames; ++i) {
    const HostImage img = scene.frame(i);
    cv::Mat grey;
    cv::cvtColor(cv::Mat(height, width, CV_8UC3, const_cast<std::uint8_t*>(img.bytes.data())), grey, cv::COLOR_BGR2GRAY);
    frames.push_back(grey);
  }
  return frames;
}

BenchRow bench_opencv(const StageContext& ctx, const std::vector<cv::Mat>& frames, const std::string& impl,
                      const std::function<cv::Ptr<cv::BackgroundSubtractor>()>& make) {
  const int w = frames[0].cols, h = frames[0].rows;
  BenchRow row = make_row(kStage, impl, fmt::format("OpenCV {} CPU, {} threads", CV_VERSION, cv::getNumThreads()), false, w, h);
  cv::Ptr<cv::BackgroundSubtractor> model;
  cv::Mat mask;
  std::size_t t = 0;
  const double setup = time_ms([&] {
    model = make();
    model->apply(frames[t++ % frames.size()], mask);
  });
  fill_row(row, time_frames(LoopSettings::from(ctx.options), [&] { model->apply(frames[t++ % frames.size()], mask); }), setup);
  return row;
}

BenchRow bench_device(const StageContext& ctx, const BenchDevice& target, const std::vector<cv::Mat>& frames) {
  Device& device = *target.device;
  const int w = frames[0].cols, h = frames[0].rows;
  BenchRow row = make_row(kStage, std::string(to_string(target.info.backend)), target.info.name, target.info.software, w, h);
  const ImageDesc desc{w, h, 1, PixelFormat::u8};
  BackgroundParams params;
  params.components = 4;
  auto frame = device.create_image(desc);
  auto mask = device.create_image(desc);
  HostImage out(desc);
  std::unique_ptr<BackgroundModel> model;
  auto stream = device.create_stream();
  std::size_t t = 0;
  auto one_frame = [&] {
    const cv::Mat& f = frames[t++ % frames.size()];
    device.upload(*stream, ConstImageView{f.ptr<std::uint8_t>(0), desc, std::size_t(f.step)}, *frame);
    model->enqueue(*stream, *frame, *mask);
    device.download(*stream, *mask, out.view());
    stream->finish();
  };
  const double setup = time_ms([&] {
    model = device.create_background_model(params, desc);
    one_frame();
  });
  fill_row(row, time_frames(LoopSettings::from(ctx.options), one_frame, [&] { return last_device_ms(*stream); }), setup);
  return row;
}

}  // namespace

std::vector<BenchRow> run_gmm(const StageContext& ctx) {
  std::vector<BenchRow> rows;
  for (const auto& [width, height] : ctx.options.sizes) {
    const auto frames = scene_frames(width, height);
    if (ctx.options.include_anchor) {
      ctx.say(fmt::format("{} {}x{}: OpenCV bgsegm MOG and MOG2", kStage, width, height));
      rows.push_back(bench_opencv(ctx, frames, "opencv_bgsegm_mog", [] { return cv::bgsegm::createBackgroundSubtractorMOG(200, 4); }));
      rows.push_back(bench_opencv(ctx, frames, "opencv_mog2", [] { return cv::createBackgroundSubtractorMOG2(500, 16, false); }));
    }
    for (const auto& target : ctx.devices) {
      ctx.say(fmt::format("{} {}x{}: {}", kStage, width, height, describe(target.info)));
      try {
        rows.push_back(bench_device(ctx, target, frames));
      } catch (const Error& e) {
        ctx.say(fmt::format("{} {}x{}: skipped {}: {}", kStage, width, height, target.info.name, e.what()));
      }
    }
  }
  return rows;
}

}  // namespace aquavis::bench
