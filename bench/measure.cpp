// Timing loops (see measure.hpp). steady_clock throughout.
#include "measure.hpp"

#include <algorithm>
#include <chrono>

#include "stats.hpp"

namespace aquavis::bench {

using Clock = std::chrono::steady_clock;

namespace {
double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}
}  // namespace

LoopSettings LoopSettings::from(const BenchOptions& o) {
  return {o.min_seconds, o.min_frames, o.warmup_frames, o.max_frames};
}

double time_ms(const std::function<void()>& work) {
  const auto t0 = Clock::now();
  work();
  return ms_between(t0, Clock::now());
}

FrameSamples time_frames(const LoopSettings& s, const std::function<void()>& frame,
                         const std::function<std::optional<double>()>& device_ms) {
  for (int i = 0; i < s.warmup_frames; ++i) frame();
  FrameSamples samples;
  const int cap = std::max(1, s.max_frames);
  const int need = std::clamp(s.min_frames, 1, cap);
  samples.wall_ms.reserve(std::size_t(std::min(cap, 4096)));
  const auto start = Clock::now();
  double elapsed_s = 0;
  while (int(samples.wall_ms.size()) < cap) {
    const auto t0 = Clock::now();
    frame();
    const auto t1 = Clock::now();
    samples.wall_ms.push_back(ms_between(t0, t1));
    if (device_ms)
      if (auto d = device_ms()) samples.device_ms.push_back(*d);
    elapsed_s = std::chrono::duration<double>(t1 - start).count();
    if (int(samples.wall_ms.size()) >= need && elapsed_s >= s.min_seconds) break;
  }
  return samples;
}

void fill_row(BenchRow& row, const FrameSamples& samples, double setup_ms) {
  const Summary wall = summarize(samples.wall_ms);
  row.frames = int(samples.wall_ms.size());
  row.median_ms = wall.median;
  row.p95_ms = wall.p95;
  row.fps = wall.median > 0 ? 1000.0 / wall.median : 0.0;
  row.device_ms = samples.device_ms.empty() ? std::nullopt : std::optional<double>(median(samples.device_ms));
  row.setup_ms = setup_ms;
}

BenchRow make_row(std::string stage, std::string impl, std::string device, bool software, int width, int height) {
  BenchRow row;
  row.stage = std::move(stage);
  row.impl = std::move(impl);
  row.device = std::move(device);
  row.software = software;
  row.width = width;
  row.height = height;
  return row;
}

std::optional<double> last_device_ms(const Stream& stream) {
  const auto timings = stream.timings();
  if (timings.empty()) return std::nullopt;
  double sum = 0;
  for (const auto& t : timings) sum += t.ms;
  return sum;
}

}  // namespace aquavis::bench
