// Stage "detect": the whole detector of one frame -- upload, model update, 3x3 opening and 8-connected
// regions on the device, only the regions downloaded (aquavis::Detector, mask download off) -- grey and
// colour, every device, beside OpenCV doing the same job: bgsegm MOG (K = 4, the anchor) or MOG2 (CPU,
// and OpenCL with the opening on the UMat), morphologyEx opening and connectedComponentsWithStats.
#include <fmt/format.h>

#include "aquavis/detector.hpp"
#include "aquavis/error.hpp"
#include "anchor_background.hpp"
#include "measure.hpp"
#include "stages.hpp"

namespace aquavis::bench {
namespace {

constexpr const char* kStage = "detect";

BenchRow bench_device(const StageContext& ctx, const BenchDevice& target, const std::vector<cv::Mat>& frames) {
  const int w = frames[0].cols, h = frames[0].rows, c = frames[0].channels();
  BenchRow row = make_row(kStage, std::string(to_string(target.info.backend)), target.info.name, target.info.software, w, h);
  row.variant = variant_name(c);
  const ImageDesc desc{w, h, c, PixelFormat::u8};
  DetectorParams params;
  params.background.components = 4;
  params.download_mask = false;
  std::unique_ptr<Detector> detector;
  std::size_t t = 0, regions = 0;
  auto one_frame = [&] {
    const cv::Mat& f = frames[t++ % frames.size()];
    regions += detector->detect(ConstImageView{f.ptr<std::uint8_t>(0), desc, std::size_t(f.step)}).regions.size();
  };
  const double setup = time_ms([&] {
    detector = std::make_unique<Detector>(*target.device, params);
    one_frame();
  });
  // The detector's stream is its own: device time is not reported for this stage (wall time only).
  fill_row(row, time_frames(LoopSettings::from(ctx.options), one_frame), setup);
  if (regions == 0) ctx.say(fmt::format("{} {}x{}: note: no regions found on {}", kStage, w, h, target.info.name));
  return row;
}

}  // namespace

std::vector<BenchRow> run_detect(const StageContext& ctx) {
  return run_background_stage(ctx, kStage, true, bench_device);
}

}  // namespace aquavis::bench
