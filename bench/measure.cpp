// Timing loops (see measure.hpp). steady_clock throughout.
#include "measure.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <map>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

#include "aquavis/error.hpp"
#include "stages.hpp"
#include "stats.hpp"

namespace aquavis::bench {

using Clock = std::chrono::steady_clock;

namespace {

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

class LambdaJob final : public FrameJob {
 public:
  LambdaJob(std::function<void()> frame, const Stream* stream, std::function<std::vector<DispatchTiming>()> timings)
      : frame_(std::move(frame)), stream_(stream), timings_(std::move(timings)) {}
  void frame() override { frame_(); }
  const Stream* stream() const override { return stream_; }
  std::vector<DispatchTiming> timings() const override { return timings_ ? timings_() : FrameJob::timings(); }

 private:
  std::function<void()> frame_;
  const Stream* stream_;
  std::function<std::vector<DispatchTiming>()> timings_;
};

// Per-frame sums of the named steps, kept in first-seen order.
class StepSamples {
 public:
  void add(const std::vector<StepTime>& steps) {
    std::map<std::string, double> frame;
    for (const auto& s : steps) {
      if (!index_.count(s.name)) {
        index_[s.name] = names_.size();
        names_.push_back(s.name);
        samples_.emplace_back();
      }
      frame[s.name] += s.median_ms;
    }
    for (const auto& [name, ms] : frame) samples_[index_[name]].push_back(ms);
  }
  std::vector<StepTime> medians() const {
    std::vector<StepTime> out;
    for (std::size_t i = 0; i < names_.size(); ++i) out.push_back({names_[i], median(samples_[i])});
    return out;
  }

 private:
  std::vector<std::string> names_;
  std::map<std::string, std::size_t> index_;
  std::vector<std::vector<double>> samples_;
};

std::vector<StepTime> device_steps(const FrameJob& job) {
  std::vector<StepTime> steps;
  for (const auto& t : job.timings()) steps.push_back({t.name, t.ms});
  return steps;
}

}  // namespace

std::unique_ptr<FrameJob> lambda_job(std::function<void()> frame, const Stream* stream) {
  return std::make_unique<LambdaJob>(std::move(frame), stream, nullptr);
}

std::unique_ptr<FrameJob> lambda_job(std::function<void()> frame, std::function<std::vector<DispatchTiming>()> timings) {
  return std::make_unique<LambdaJob>(std::move(frame), nullptr, std::move(timings));
}

LoopSettings LoopSettings::from(const BenchOptions& o) {
  return {o.min_seconds, o.min_frames, o.warmup_frames, o.max_frames};
}

double time_ms(const std::function<void()>& work) {
  const auto t0 = Clock::now();
  work();
  return ms_between(t0, Clock::now());
}

BenchRow measure(const LoopSettings& s, BenchRow row, const JobFactory& make) {
  std::unique_ptr<FrameJob> job;
  row.setup_ms = time_ms([&] {
    job = make();
    job->frame();
  });
  // Warm-up: up to warmup_frames, but not more than a quarter of the row's budget after the first.
  const auto warm_start = Clock::now();
  for (int i = 0; i < s.warmup_frames; ++i) {
    if (i > 0 && std::chrono::duration<double>(Clock::now() - warm_start).count() >= 0.25 * s.min_seconds) break;
    job->prepare();
    job->frame();
    ++row.warmup_frames;
  }
  const int cap = std::max(1, s.max_frames);
  const int need = std::clamp(s.min_frames, 1, cap);
  std::vector<double> wall, device, upload, download;
  StepSamples steps;
  wall.reserve(std::size_t(std::min(cap, 4096)));
  double timed_s = 0;  // time spent in timed frames only (prepare() is not counted against the budget)
  while (int(wall.size()) < cap) {
    job->prepare();
    const auto t0 = Clock::now();
    job->frame();
    const auto t1 = Clock::now();
    wall.push_back(ms_between(t0, t1));
    timed_s += std::chrono::duration<double>(t1 - t0).count();
    const auto frame_steps = device_steps(*job);
    if (!frame_steps.empty()) {
      double sum = 0, up = 0, down = 0;
      for (const auto& st : frame_steps) {
        sum += st.median_ms;
        if (st.name == "upload") up += st.median_ms;
        if (st.name == "download") down += st.median_ms;
      }
      device.push_back(sum);
      upload.push_back(up);
      download.push_back(down);
    }
    if (auto parts = job->parts(); !parts.empty()) steps.add(parts);
    else steps.add(frame_steps);
    if (int(wall.size()) >= need && timed_s >= s.min_seconds) break;
  }
  const Summary summary = summarize(wall);
  row.frames = int(wall.size());
  row.median_ms = summary.median;
  row.p95_ms = summary.p95;
  row.p99_ms = summary.p99;
  row.fps = summary.median > 0 ? 1000.0 / summary.median : 0.0;
  if (!device.empty()) {
    row.device_ms = median(device);
    row.upload_ms = median(upload);
    row.download_ms = median(download);
  }
  row.steps = steps.medians();
  return row;
}

BenchRow make_row(std::string stage, std::string impl, std::string device, bool software, int width, int height,
                  std::string variant) {
  BenchRow row;
  row.stage = std::move(stage);
  row.impl = std::move(impl);
  row.variant = std::move(variant);
  row.device = std::move(device);
  row.software = software;
  row.width = width;
  row.height = height;
  return row;
}

BenchRow device_row(const std::string& stage, const BenchDevice& target, int width, int height, std::string variant,
                    const std::string& impl_suffix) {
  return make_row(stage, std::string(to_string(target.info.backend)) + impl_suffix, target.info.name,
                  target.info.software, width, height, std::move(variant));
}

std::string opencv_cpu_device() { return fmt::format("OpenCV {} CPU, {} threads", CV_VERSION, cv::getNumThreads()); }

namespace {

std::string what(const BenchRow& r) {
  return fmt::format("{} {}x{}{}{}", r.stage, r.width, r.height, r.variant.empty() ? "" : " ", r.variant);
}

}  // namespace

void add_row(const StageContext& ctx, std::vector<BenchRow>& rows, BenchRow identity, const JobFactory& make) {
  const std::string label = what(identity) + ": " + identity.impl + " (" + identity.device + ")";
  ctx.say(label);
  try {
    rows.push_back(measure(ctx.loop(), std::move(identity), make));
    const BenchRow& r = rows.back();
    ctx.say(fmt::format("{}: median {:.3f} ms over {} frames (setup {:.1f} ms)", label, r.median_ms, r.frames,
                        r.setup_ms));
  } catch (const Error& e) {
    ctx.say(fmt::format("{}: skipped: {}: {}", label, to_string(e.kind()), e.what()));
  } catch (const cv::Exception& e) {
    ctx.say(fmt::format("{}: skipped: OpenCV: {}", label, e.what()));
  }
}

void add_device_rows(const StageContext& ctx, std::vector<BenchRow>& rows, const std::string& stage, int width,
                     int height, const std::string& variant, const DeviceJobMaker& make,
                     const std::string& impl_suffix) {
  for (const auto& target : ctx.devices)
    add_row(ctx, rows, device_row(stage, target, width, height, variant, impl_suffix),
            [&] { return make(*target.device); });
}

}  // namespace aquavis::bench
