// Stage "enhance": MSRCR colour enhancement of a synthetic frame, per size on the OpenCV anchor and on
// every device. Device frames are upload + enqueue + download + finish, with the plan, images and
// stream made once per row.
#include <fmt/format.h>

#include <opencv2/core.hpp>

#include "anchor_msrcr.hpp"
#include "stages.hpp"
#include "synthetic_frame.hpp"
#include "aquavis/ops/msrcr.hpp"

namespace aquavis::bench {
namespace {

constexpr const char* kStage = "enhance";

class EnhanceJob final : public FrameJob {
 public:
  EnhanceJob(Device& device, const MsrcrParams& params, std::shared_ptr<const HostImage> frame)
      : device_(device), frame_(std::move(frame)) {
    src_ = device.create_image(frame_->desc);
    msrcr_ = make_msrcr(device, params, frame_->desc);
    dst_ = device.create_image(msrcr_->output_desc());
    output_ = HostImage(msrcr_->output_desc());
    stream_ = device.create_stream();
  }
  void frame() override {
    device_.upload(*stream_, frame_->view(), *src_);
    msrcr_->enqueue(*stream_, *src_, *dst_);
    device_.download(*stream_, *dst_, output_.view());
    stream_->finish();
  }
  const Stream* stream() const override { return stream_.get(); }

 private:
  Device& device_;
  std::shared_ptr<const HostImage> frame_;
  std::unique_ptr<DeviceImage> src_, dst_;
  std::unique_ptr<Msrcr> msrcr_;
  HostImage output_;
  std::unique_ptr<Stream> stream_;  // last: it goes first, before the images it refers to
};

DeviceJobMaker enhance_job(const MsrcrParams& params, int width, int height) {
  auto frame = std::make_shared<const HostImage>(make_synthetic_frame(width, height));
  return [params, frame](Device& device) { return std::make_unique<EnhanceJob>(device, params, frame); };
}

std::vector<BenchRow> run(const StageContext& ctx) {
  std::vector<BenchRow> rows;
  for (const auto& [width, height] : ctx.options.sizes) {
    const HostImage frame = make_synthetic_frame(width, height);
    if (ctx.options.include_anchor) {
      const cv::Mat input(height, width, CV_8UC3, const_cast<std::uint8_t*>(frame.bytes.data()), frame.desc.row_bytes());
      auto output = std::make_shared<cv::Mat>();
      add_row(ctx, rows, make_row(kStage, kAnchorMsrcrName, anchor_device_name(), false, width, height), [&] {
        auto anchor = std::make_shared<AnchorMsrcr>(ctx.options.msrcr, width, height);
        return lambda_job([anchor, input, output] { anchor->run(input, *output); });
      });
    }
    add_device_rows(ctx, rows, kStage, width, height, "", enhance_job(ctx.options.msrcr, width, height));
  }
  return rows;
}

SetupJob setup(const BenchOptions& options, int width, int height) {
  return {"", enhance_job(options.msrcr, width, height)};
}

}  // namespace

StageEntry enhance_stage() { return {kStage, kAnchorMsrcrName, &run, &setup}; }

}  // namespace aquavis::bench
