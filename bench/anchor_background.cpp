#include "anchor_background.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>

#include <opencv2/bgsegm.hpp>
#include <opencv2/core/ocl.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include "aquavis/error.hpp"

namespace aquavis::bench {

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

namespace {

// Switches OpenCV's OpenCL path on for the job's life (the other anchors stay on the CPU).
bool use_opencv_opencl() {
  cv::ocl::setUseOpenCL(true);
  if (!cv::ocl::useOpenCL()) {
    cv::ocl::setUseOpenCL(false);
    return false;
  }
  return true;
}

class BackgroundAnchorJob final : public FrameJob {
 public:
  BackgroundAnchorJob(const std::vector<cv::Mat>& frames, BackgroundAnchor anchor, bool post_process)
      : frames_(frames), opencl_(anchor == BackgroundAnchor::mog2_opencl), post_process_(post_process) {
    if (opencl_) {
      if (!use_opencv_opencl())
        throw Error(ErrorKind::backend_unavailable, "OpenCV has no OpenCL device for the MOG2 anchor");
      for (const auto& f : frames) uframes_.push_back(f.getUMat(cv::ACCESS_READ).clone());
    }
    kernel_ = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
    if (anchor == BackgroundAnchor::mog) model_ = cv::bgsegm::createBackgroundSubtractorMOG(200, 4);
    else model_ = cv::createBackgroundSubtractorMOG2(500, 16, false);
  }
  ~BackgroundAnchorJob() override {
    if (opencl_) cv::ocl::setUseOpenCL(false);
  }
  void frame() override {
    const std::size_t i = t_++ % frames_.size();
    if (opencl_) {
      model_->apply(uframes_[i], umask_);
      if (post_process_) cv::morphologyEx(umask_, umask_, cv::MORPH_OPEN, kernel_);
      umask_.copyTo(mask_);  // the mask (or its regions) must reach the host
    } else {
      model_->apply(frames_[i], mask_);
      if (post_process_) cv::morphologyEx(mask_, mask_, cv::MORPH_OPEN, kernel_);
    }
    if (post_process_) cv::connectedComponentsWithStats(mask_, labels_, stats_, centroids_, 8);
  }

 private:
  const std::vector<cv::Mat>& frames_;
  bool opencl_, post_process_;
  std::vector<cv::UMat> uframes_;
  cv::Mat kernel_, mask_, labels_, stats_, centroids_;
  cv::UMat umask_;
  cv::Ptr<cv::BackgroundSubtractor> model_;
  std::size_t t_ = 0;
};

}  // namespace

std::unique_ptr<FrameJob> background_anchor_job(const std::vector<cv::Mat>& frames, BackgroundAnchor anchor,
                                                bool post_process) {
  return std::make_unique<BackgroundAnchorJob>(frames, anchor, post_process);
}

BenchRow background_anchor_row(const char* stage, BackgroundAnchor anchor, int width, int height, int channels) {
  std::string device = opencv_cpu_device();
  bool software = false;
  if (anchor == BackgroundAnchor::mog2_opencl && use_opencv_opencl()) {
    const cv::ocl::Device& d = cv::ocl::Device::getDefault();
    device = fmt::format("OpenCV {} OpenCL: {}", CV_VERSION, d.name());
    software = d.type() == cv::ocl::Device::TYPE_CPU;
    cv::ocl::setUseOpenCL(false);
  }
  return make_row(stage, anchor_impl(anchor), device, software, width, height, variant_name(channels));
}

std::vector<BenchRow> run_background_stage(const StageContext& ctx, const char* stage, bool post_process,
                                           BackgroundJobMaker device_job) {
  std::vector<BenchRow> rows;
  for (const auto& [width, height] : ctx.options.sizes)
    for (int channels : {1, 3}) {
      const auto& frames = ctx.frames.get(width, height, channels);
      if (ctx.options.include_anchor)
        for (auto anchor : {BackgroundAnchor::mog, BackgroundAnchor::mog2, BackgroundAnchor::mog2_opencl})
          add_row(ctx, rows, background_anchor_row(stage, anchor, width, height, channels),
                  [&] { return background_anchor_job(frames, anchor, post_process); });
      // The maker keeps its own reference; the cache keeps the frames for the run anyway.
      auto shared = std::shared_ptr<const std::vector<cv::Mat>>(&frames, [](const std::vector<cv::Mat>*) {});
      add_device_rows(ctx, rows, stage, width, height, variant_name(channels), device_job(shared));
    }
  return rows;
}

SetupJob background_setup_job(int width, int height, BackgroundJobMaker device_job) {
  SceneFrames scene;
  auto frames = std::make_shared<const std::vector<cv::Mat>>(scene.get(width, height, 3));
  return {variant_name(3), device_job(frames)};
}

}  // namespace aquavis::bench
