#include "anchor_background.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>

#include <opencv2/bgsegm.hpp>
#include <opencv2/core/ocl.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include "aquavis/error.hpp"
#include "aquavis/synthetic_scene.hpp"
#include "measure.hpp"

namespace aquavis::bench {

std::vector<cv::Mat> background_frames(int width, int height, int channels) {
  SyntheticSceneParams sp;
  sp.width = width;
  sp.height = height;
  const SyntheticScene scene(sp);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 32; ++i) {
    const HostImage img = scene.frame(i);
    const cv::Mat bgr(height, width, CV_8UC3, const_cast<std::uint8_t*>(img.bytes.data()));
    cv::Mat f;
    if (channels == 1) cv::cvtColor(bgr, f, cv::COLOR_BGR2GRAY);
    else f = bgr.clone();
    frames.push_back(f);
  }
  return frames;
}

void point_opencv_at_cpu_opencl(const StageContext& ctx) {
  if (std::getenv("OPENCV_OPENCL_DEVICE")) return;
  std::vector<DeviceInfo> devices;
  try {
    devices = enumerate_devices(Backend::opencl);
  } catch (const Error&) {
    return;  // no OpenCL at all: the anchor row says it is skipped
  }
  const bool any_gpu = std::any_of(devices.begin(), devices.end(), [](const DeviceInfo& d) { return d.gpu; });
  if (devices.empty() || any_gpu) return;
  setenv("OPENCV_OPENCL_DEVICE", ":CPU:", 0);
  ctx.say("OpenCV's OpenCL anchors run on the CPU OpenCL device (" + devices.front().name +
          "): OPENCV_OPENCL_DEVICE=:CPU: (there is no OpenCL GPU)");
}

const char* anchor_impl(BackgroundAnchor anchor) {
  switch (anchor) {
    case BackgroundAnchor::mog: return "opencv_bgsegm_mog";
    case BackgroundAnchor::mog2: return "opencv_mog2";
    case BackgroundAnchor::mog2_opencl: return "opencv_mog2_ocl";
  }
  return "opencv";
}

BenchRow bench_background_anchor(const StageContext& ctx, const char* stage, const std::vector<cv::Mat>& frames,
                                 BackgroundAnchor anchor, bool post_process) {
  const bool opencl = anchor == BackgroundAnchor::mog2_opencl;
  std::string device = fmt::format("OpenCV {} CPU, {} threads", CV_VERSION, cv::getNumThreads());
  if (opencl) {
    cv::ocl::setUseOpenCL(true);
    if (!cv::ocl::useOpenCL())
      throw Error(ErrorKind::backend_unavailable, "OpenCV has no OpenCL device for the MOG2 anchor");
    const cv::ocl::Device& d = cv::ocl::Device::getDefault();
    device = fmt::format("OpenCV {} OpenCL: {}", CV_VERSION, d.name());
  }
  const int w = frames[0].cols, h = frames[0].rows;
  BenchRow row = make_row(stage, anchor_impl(anchor), device, opencl ? cv::ocl::Device::getDefault().type() == cv::ocl::Device::TYPE_CPU : false, w, h);
  row.variant = variant_name(frames[0].channels());
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  cv::Ptr<cv::BackgroundSubtractor> model;
  std::vector<cv::UMat> uframes;
  if (opencl)
    for (const auto& f : frames) uframes.push_back(f.getUMat(cv::ACCESS_READ).clone());
  cv::Mat mask, labels, stats, centroids;
  cv::UMat umask;
  std::size_t t = 0;
  auto one_frame = [&] {
    const std::size_t i = t++ % frames.size();
    if (opencl) {
      model->apply(uframes[i], umask);
      if (post_process) cv::morphologyEx(umask, umask, cv::MORPH_OPEN, kernel);
      umask.copyTo(mask);  // the mask (or its regions) must reach the host
    } else {
      model->apply(frames[i], mask);
      if (post_process) cv::morphologyEx(mask, mask, cv::MORPH_OPEN, kernel);
    }
    if (post_process) cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8);
  };
  const double setup = time_ms([&] {
    if (anchor == BackgroundAnchor::mog) model = cv::bgsegm::createBackgroundSubtractorMOG(200, 4);
    else model = cv::createBackgroundSubtractorMOG2(500, 16, false);
    one_frame();
  });
  fill_row(row, time_frames(LoopSettings::from(ctx.options), one_frame), setup);
  if (opencl) cv::ocl::setUseOpenCL(false);
  return row;
}

std::vector<BenchRow> run_background_stage(const StageContext& ctx, const char* stage, bool post_process,
                                           BackgroundDeviceRow device_row) {
  std::vector<BenchRow> rows;
  for (const auto& [width, height] : ctx.options.sizes)
    for (int channels : {1, 3}) {
      const auto frames = background_frames(width, height, channels);
      const std::string what = fmt::format("{} {}x{} {}", stage, width, height, variant_name(channels));
      if (ctx.options.include_anchor) {
        ctx.say(what + ": OpenCV bgsegm MOG and MOG2 (CPU, OpenCL)" +
                (post_process ? " + morphologyEx + connectedComponentsWithStats" : ""));
        for (auto anchor : {BackgroundAnchor::mog, BackgroundAnchor::mog2, BackgroundAnchor::mog2_opencl}) try {
            rows.push_back(bench_background_anchor(ctx, stage, frames, anchor, post_process));
          } catch (const Error& e) {
            ctx.say(what + ": skipped " + anchor_impl(anchor) + ": " + e.what());
          }
      }
      for (const auto& target : ctx.devices) {
        ctx.say(what + ": " + describe(target.info));
        try {
          rows.push_back(device_row(ctx, target, frames));
        } catch (const Error& e) {
          ctx.say(what + ": skipped " + target.info.name + ": " + e.what());
        }
      }
    }
  return rows;
}

}  // namespace aquavis::bench
