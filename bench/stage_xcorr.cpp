// Stage "xcorr": the Siamese trackers' cross-correlation alone, data already on the device -- SiamRPN++'s
// depthwise case (256 channels, 5x5 template over a 29x29 search map) and SiamRPN's up-channel 2k and 4k
// cases (256 channels, 10 and 20 kernels of 4x4 over 20x20) and the siam tracker's own (12 channels, 30
// kernels of 16x16 over 32x32) -- beside OpenCV doing the same correlations with matchTemplate (TM_CCORR,
// the anchor) and filter2D, one call per channel and kernel, in the same run. Sizes do not apply: the row's
// width x height is the search map's.
#include <fmt/format.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "aquavis/reference/xcorr.hpp"
#include "stages.hpp"
#include "aquavis/ops/cross_correlation.hpp"

namespace aquavis::bench {
namespace {

constexpr const char* kStage = "xcorr";
using reference::XCorrMode;
using reference::XCorrPlan;

struct Shape {
  const char* variant;
  XCorrPlan plan;
};

XCorrPlan make_plan(XCorrMode mode, int channels, int kernels, int t, int s) {
  XCorrPlan p;
  p.mode = mode;
  p.channels = channels;
  p.out_channels = kernels;
  p.template_height = p.template_width = t;
  p.search_height = p.search_width = s;
  return p;
}

const Shape kShapes[] = {
    {"depthwise_256ch_5x5", make_plan(XCorrMode::depthwise, 256, 1, 5, 29)},
    {"upchannel_2k_256ch_4x4", make_plan(XCorrMode::up_channel, 256, 10, 4, 20)},
    {"upchannel_4k_256ch_4x4", make_plan(XCorrMode::up_channel, 256, 20, 4, 20)},
    {"siam_tracker_12ch_30x16x16", make_plan(XCorrMode::up_channel, 12, 30, 16, 32)},
};

std::vector<float> random_values(long long n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> v(static_cast<std::size_t>(n));
  for (float& x : v) x = u(rng);
  return v;
}

// One plane of `values` as a cv::Mat header.
cv::Mat plane(const std::vector<float>& values, int index, int h, int w) {
  return cv::Mat(h, w, CV_32F, const_cast<float*>(values.data()) + std::size_t(index) * std::size_t(h * w));
}

// OpenCV: every (kernel, channel) correlation by one call, summed over the channels for up-channel.
std::unique_ptr<FrameJob> opencv_job(const XCorrPlan& p, bool filter2d) {
  auto templ = std::make_shared<std::vector<float>>(random_values(p.template_shape().elements(), 1));
  auto search = std::make_shared<std::vector<float>>(random_values(p.search_shape().elements(), 2));
  const reference::TensorShape os = p.output_shape();
  auto out = std::make_shared<std::vector<cv::Mat>>(std::size_t(os.channels));
  return lambda_job([p, templ, search, out, filter2d, os] {
    const int th = p.template_height, tw = p.template_width, sh = p.search_height, sw = p.search_width;
    cv::Mat one, full;
    for (int k = 0; k < os.channels; ++k) {
      cv::Mat& acc = (*out)[std::size_t(k)];
      acc = cv::Mat::zeros(os.height, os.width, CV_32F);
      const int c0 = p.mode == XCorrMode::up_channel ? 0 : k, c1 = p.mode == XCorrMode::up_channel ? p.channels : k + 1;
      for (int c = c0; c < c1; ++c) {
        const cv::Mat t = plane(*templ, p.mode == XCorrMode::up_channel ? k * p.channels + c : c, th, tw);
        const cv::Mat s = plane(*search, c, sh, sw);
        if (filter2d) {  // filter2D correlates; anchor (0, 0) puts the valid part top-left
          cv::filter2D(s, full, CV_32F, t, cv::Point(0, 0), 0, cv::BORDER_CONSTANT);
          one = full(cv::Rect(0, 0, os.width, os.height));
        } else {
          cv::matchTemplate(s, t, one, cv::TM_CCORR);
        }
        acc += one;
      }
    }
  });
}

DeviceJobMaker device_job(const XCorrPlan& p) {
  return [p](Device& device) -> std::unique_ptr<FrameJob> {
    struct Job final : FrameJob {
      std::unique_ptr<CrossCorrelation> xcorr;
      std::unique_ptr<Stream> queue;
      std::unique_ptr<DeviceTensor> t, s, o;
      void frame() override {
        xcorr->enqueue(*queue, *t, *s, *o);
        queue->finish();
      }
      const Stream* stream() const override { return queue.get(); }
    };
    auto job = std::make_unique<Job>();
    job->xcorr = make_xcorr(device, p);
    job->queue = device.create_stream();
    job->t = device.create_tensor(p.template_shape());
    job->s = device.create_tensor(p.search_shape());
    job->o = device.create_tensor(p.output_shape());
    const std::vector<float> templ = random_values(p.template_shape().elements(), 1);
    const std::vector<float> search = random_values(p.search_shape().elements(), 2);
    device.upload_tensor(*job->queue, templ.data(), *job->t);
    device.upload_tensor(*job->queue, search.data(), *job->s);
    job->queue->finish();
    return job;
  };
}

std::vector<BenchRow> run(const StageContext& ctx) {
  std::vector<BenchRow> rows;
  for (const Shape& shape : kShapes) {
    const XCorrPlan& p = shape.plan;
    if (ctx.options.include_anchor) {
      add_row(ctx, rows, make_row(kStage, "opencv_matchtemplate", opencv_cpu_device(), false, p.search_width, p.search_height, shape.variant),
              [p] { return opencv_job(p, false); });
      add_row(ctx, rows, make_row(kStage, "opencv_filter2d", opencv_cpu_device(), false, p.search_width, p.search_height, shape.variant),
              [p] { return opencv_job(p, true); });
    }
    add_device_rows(ctx, rows, kStage, p.search_width, p.search_height, shape.variant, device_job(p));
  }
  return rows;
}

SetupJob setup(const BenchOptions&, int, int) { return {kShapes[0].variant, device_job(kShapes[0].plan)}; }

}  // namespace

StageEntry xcorr_stage() { return {kStage, "opencv_matchtemplate", &run, &setup}; }

}  // namespace aquavis::bench
