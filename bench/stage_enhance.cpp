// Stage "enhance": MSRCR colour enhancement of a synthetic frame, per size on the OpenCV anchor and on
// every device. Device frames are upload + enqueue + download + finish, with the plan, images and
// stream made once per row.
#include <fmt/format.h>

#include <opencv2/core.hpp>

#include "aquavis/error.hpp"
#include "anchor_msrcr.hpp"
#include "measure.hpp"
#include "stages.hpp"
#include "synthetic_frame.hpp"

namespace aquavis::bench {
namespace {

constexpr const char* kStage = "enhance";

BenchRow bench_anchor(const StageContext& ctx, const HostImage& frame) {
  const int w = frame.desc.width, h = frame.desc.height;
  const cv::Mat input(h, w, CV_8UC3, const_cast<std::uint8_t*>(frame.bytes.data()), frame.desc.row_bytes());
  BenchRow row = make_row(kStage, kAnchorMsrcrName, anchor_device_name(), false, w, h);
  std::unique_ptr<AnchorMsrcr> anchor;
  cv::Mat output;
  const double setup = time_ms([&] {
    anchor = std::make_unique<AnchorMsrcr>(ctx.options.msrcr, w, h);
    anchor->run(input, output);
  });
  fill_row(row, time_frames(LoopSettings::from(ctx.options), [&] { anchor->run(input, output); }), setup);
  return row;
}

BenchRow bench_device(const StageContext& ctx, const BenchDevice& target, const HostImage& frame) {
  Device& device = *target.device;
  const int w = frame.desc.width, h = frame.desc.height;
  BenchRow row = make_row(kStage, std::string(to_string(target.info.backend)), target.info.name, target.info.software, w, h);
  // Declared before the stream so that the stream goes first should a frame throw mid-flight.
  auto src = device.create_image(frame.desc);
  std::unique_ptr<Msrcr> msrcr;
  std::unique_ptr<DeviceImage> dst;
  HostImage output;
  auto stream = device.create_stream();
  auto one_frame = [&] {
    device.upload(*stream, frame.view(), *src);
    msrcr->enqueue(*stream, *src, *dst);
    device.download(*stream, *dst, output.view());
    stream->finish();
  };
  const double setup = time_ms([&] {
    msrcr = device.create_msrcr(ctx.options.msrcr, frame.desc);
    dst = device.create_image(msrcr->output_desc());
    output = HostImage(msrcr->output_desc());
    one_frame();
  });
  fill_row(row, time_frames(LoopSettings::from(ctx.options), one_frame, [&] { return last_device_ms(*stream); }), setup);
  return row;
}

std::string done_line(const BenchRow& r) {
  return fmt::format("{} {}x{} {}: median {:.3f} ms over {} frames (setup {:.1f} ms)", r.stage, r.width, r.height,
                     r.impl, r.median_ms, r.frames, r.setup_ms);
}

}  // namespace

std::vector<BenchRow> run_enhance(const StageContext& ctx) {
  std::vector<BenchRow> rows;
  for (const auto& [width, height] : ctx.options.sizes) {
    const HostImage frame = make_synthetic_frame(width, height);
    if (ctx.options.include_anchor) {
      ctx.say(fmt::format("{} {}x{}: {} ({})", kStage, width, height, kAnchorMsrcrName, anchor_device_name()));
      rows.push_back(bench_anchor(ctx, frame));
      ctx.say(done_line(rows.back()));
    }
    for (const auto& target : ctx.devices) {
      ctx.say(fmt::format("{} {}x{}: {}", kStage, width, height, describe(target.info)));
      try {
        rows.push_back(bench_device(ctx, target, frame));
        ctx.say(done_line(rows.back()));
      } catch (const Error& e) {
        ctx.say(fmt::format("{} {}x{}: skipped {}:{} ({}): {}: {}", kStage, width, height, to_string(target.info.backend),
                            target.info.index, target.info.name, to_string(e.kind()), e.what()));
      }
    }
  }
  return rows;
}

}  // namespace aquavis::bench
