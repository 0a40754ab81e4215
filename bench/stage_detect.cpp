// Stage "detect": the whole detector of one frame -- upload, model update, 3x3 opening and 8-connected
// regions on the device, only the regions downloaded (aquavis::Detector, mask download off) -- grey and
// colour, every device, beside OpenCV doing the same job: bgsegm MOG (K = 4, the anchor) or MOG2 (CPU,
// and OpenCL with the opening on the UMat), morphologyEx opening and connectedComponentsWithStats.
// Device, upload and download times come from Detector::last_timings (GPU-API backends).
#include "aquavis/detector.hpp"
#include "anchor_background.hpp"
#include "stages.hpp"

namespace aquavis::bench {
namespace {

constexpr const char* kStage = "detect";

DeviceJobMaker detect_job(std::shared_ptr<const std::vector<cv::Mat>> frames) {
  return [frames](Device& device) -> std::unique_ptr<FrameJob> {
    DetectorParams params;
    params.background.components = 4;
    params.download_mask = false;
    auto detector = std::make_shared<Detector>(device, params);
    const cv::Mat& f0 = frames->front();
    const ImageDesc desc{f0.cols, f0.rows, f0.channels(), PixelFormat::u8};
    return lambda_job(
        [detector, frames, desc, t = std::size_t(0)]() mutable {
          const cv::Mat& f = (*frames)[t++ % frames->size()];
          detector->detect(ConstImageView{f.ptr<std::uint8_t>(0), desc, std::size_t(f.step)});
        },
        [detector] { return detector->last_timings(); });
  };
}

std::vector<BenchRow> run(const StageContext& ctx) { return run_background_stage(ctx, kStage, true, &detect_job); }
SetupJob setup(const BenchOptions&, int width, int height) { return background_setup_job(width, height, &detect_job); }

}  // namespace

StageEntry detect_stage() { return {kStage, "opencv_bgsegm_mog", &run, &setup}; }

}  // namespace aquavis::bench
