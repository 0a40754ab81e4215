// Stage "gmm": the per-pixel Gaussian-mixture update and classification alone (K = 4), grey and colour,
// every device, beside OpenCV's bgsegm MOG (K = 4, the anchor) and MOG2 (CPU and OpenCL) on the same
// frames. A device frame is upload + update + mask download + wait.
#include "anchor_background.hpp"
#include "stages.hpp"
#include "aquavis/ops/background_model.hpp"

namespace aquavis::bench {
namespace {

constexpr const char* kStage = "gmm";

class GmmJob final : public FrameJob {
 public:
  GmmJob(Device& device, std::shared_ptr<const std::vector<cv::Mat>> frames) : device_(device), frames_(std::move(frames)) {
    const cv::Mat& f0 = frames_->front();
    desc_ = ImageDesc{f0.cols, f0.rows, f0.channels(), PixelFormat::u8};
    const ImageDesc mask_desc{f0.cols, f0.rows, 1, PixelFormat::u8};
    BackgroundParams params;
    params.components = 4;
    frame_ = device.create_image(desc_);
    mask_ = device.create_image(mask_desc);
    out_ = HostImage(mask_desc);
    model_ = make_background_model(device, params, desc_);
    stream_ = device.create_stream();
  }
  void frame() override {
    const cv::Mat& f = (*frames_)[t_++ % frames_->size()];
    device_.upload(*stream_, ConstImageView{f.ptr<std::uint8_t>(0), desc_, std::size_t(f.step)}, *frame_);
    model_->enqueue(*stream_, *frame_, *mask_);
    device_.download(*stream_, *mask_, out_.view());
    stream_->finish();
  }
  const Stream* stream() const override { return stream_.get(); }

 private:
  Device& device_;
  std::shared_ptr<const std::vector<cv::Mat>> frames_;
  ImageDesc desc_{};
  std::unique_ptr<DeviceImage> frame_, mask_;
  HostImage out_;
  std::unique_ptr<BackgroundModel> model_;
  std::unique_ptr<Stream> stream_;
  std::size_t t_ = 0;
};

DeviceJobMaker gmm_job(std::shared_ptr<const std::vector<cv::Mat>> frames) {
  return [frames](Device& device) { return std::make_unique<GmmJob>(device, frames); };
}

std::vector<BenchRow> run(const StageContext& ctx) { return run_background_stage(ctx, kStage, false, &gmm_job); }
SetupJob setup(const BenchOptions&, int width, int height) { return background_setup_job(width, height, &gmm_job); }

}  // namespace

StageEntry gmm_stage() { return {kStage, "opencv_bgsegm_mog", &run, &setup}; }

}  // namespace aquavis::bench
