// Stage "gmm": the per-pixel Gaussian-mixture update and classification alone (K = 4), grey and colour,
// every device, beside OpenCV's bgsegm MOG (K = 4, the anchor) and MOG2 (CPU and OpenCL) on the same
// frames. A device frame is upload + update + mask download + wait.
#include <fmt/format.h>

#include "aquavis/error.hpp"
#include "anchor_background.hpp"
#include "measure.hpp"
#include "stages.hpp"

namespace aquavis::bench {
namespace {

constexpr const char* kStage = "gmm";

BenchRow bench_device(const StageContext& ctx, const BenchDevice& target, const std::vector<cv::Mat>& frames) {
  Device& device = *target.device;
  const int w = frames[0].cols, h = frames[0].rows, c = frames[0].channels();
  BenchRow row = make_row(kStage, std::string(to_string(target.info.backend)), target.info.name, target.info.software, w, h);
  row.variant = variant_name(c);
  const ImageDesc desc{w, h, c, PixelFormat::u8}, mask_desc{w, h, 1, PixelFormat::u8};
  BackgroundParams params;
  params.components = 4;
  auto frame = device.create_image(desc);
  auto mask = device.create_image(mask_desc);
  HostImage out(mask_desc);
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
  return run_background_stage(ctx, kStage, false, bench_device);
}

}  // namespace aquavis::bench
