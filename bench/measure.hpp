// Timing one row: the setup frame, warm-up frames, then timed frames until both the frame and the time
// minimums are met (or the cap is hit); and turning the samples into a BenchRow.
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "aquavis/bench/bench.hpp"
#include "aquavis/device.hpp"

namespace aquavis::bench {

struct LoopSettings {
  double min_seconds = 1.0;
  int min_frames = 15;
  int warmup_frames = 3;
  int max_frames = 2000;
  static LoopSettings from(const BenchOptions& options);
};

struct FrameSamples {
  std::vector<double> wall_ms;    // per timed frame
  std::vector<double> device_ms;  // per timed frame that reported device timings
};

// Wall time of one call, in ms.
double time_ms(const std::function<void()>& work);

// Runs `frame` warmup_frames times untimed, then timed. `device_ms`, when given, is called after each
// timed frame, outside its wall time, and returns that frame's device time (nullopt when none).
FrameSamples time_frames(const LoopSettings& settings, const std::function<void()>& frame,
                         const std::function<std::optional<double>()>& device_ms = {});

// A row with its identity filled in and no measurements yet.
BenchRow make_row(std::string stage, std::string impl, std::string device, bool software, int width, int height);

// The device time of the stream's last submission (sum of its timings), or nullopt on the CPU backend.
std::optional<double> last_device_ms(const Stream& stream);

// Fills frames, median_ms, p95_ms, fps, device_ms and setup_ms of `row` from the samples.
void fill_row(BenchRow& row, const FrameSamples& samples, double setup_ms);

}  // namespace aquavis::bench
