// Timing one row: the setup (creation + first frame), warm-up frames, then timed frames until both the
// frame and the time minimums are met (or the cap is hit); and turning the samples into a BenchRow.
// Every implementation -- a device or an OpenCV anchor -- is a FrameJob made by a factory, so that the
// same job serves the row and the cold/warm setup probe.
#pragma once
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "aquavis/bench/bench.hpp"
#include "aquavis/device.hpp"

namespace aquavis::bench {

struct StageContext;
struct BenchDevice;

// One implementation's work at one input size, made (plan, pipelines or programs, buffers) by its factory.
class FrameJob {
 public:
  virtual ~FrameJob() = default;
  virtual void frame() = 0;  // one steady-state frame, finished (the wait included)
  // Untimed work before each timed frame (the pipeline's track variant wakes the tracker again here).
  virtual void prepare() {}
  // The stream whose timings() describe the last frame, or nullptr (CPU, anchors, library classes that
  // keep their stream to themselves).
  virtual const Stream* stream() const { return nullptr; }
  // Device time of the last frame's steps: stream()'s timings, or what a library class reports
  // (Detector, Tracker, Pipeline::last_timings); empty when there are none (CPU backend, anchors).
  virtual std::vector<DispatchTiming> timings() const { return stream() ? stream()->timings() : std::vector<DispatchTiming>{}; }
  // Named wall times of the last frame's parts (pipeline stages), empty when the job has none.
  virtual std::vector<StepTime> parts() const { return {}; }
};

using JobFactory = std::function<std::unique_ptr<FrameJob>()>;
// A job on a device chosen later: the stage's device rows and its setup probe share it.
using DeviceJobMaker = std::function<std::unique_ptr<FrameJob>(Device&)>;

// A job whose frame is a callable (the anchors, simple device loops).
std::unique_ptr<FrameJob> lambda_job(std::function<void()> frame, const Stream* stream = nullptr);
// The same with the device time of the last frame from `timings` (a library class's last_timings).
std::unique_ptr<FrameJob> lambda_job(std::function<void()> frame, std::function<std::vector<DispatchTiming>()> timings);

struct LoopSettings {
  double min_seconds = 1.0;
  int min_frames = 10;
  int warmup_frames = 3;
  int max_frames = 2000;
  static LoopSettings from(const BenchOptions& options);
};

// Wall time of one call, in ms.
double time_ms(const std::function<void()>& work);

// The whole row: setup_ms = make() + the first frame; warm-up; timed frames (prepare() untimed before
// each); device, upload, download medians from the job's timings(); per-step medians of its parts
// when it has them (pipeline stages), else of its device steps.
BenchRow measure(const LoopSettings& settings, BenchRow identity, const JobFactory& make);

// A row with its identity filled in and no measurements yet.
BenchRow make_row(std::string stage, std::string impl, std::string device, bool software, int width, int height,
                  std::string variant = {});
// The identity of a device's row: impl = the backend's name + impl_suffix.
BenchRow device_row(const std::string& stage, const BenchDevice& target, int width, int height, std::string variant = {},
                    const std::string& impl_suffix = {});

// "OpenCV <version> CPU, <threads> threads": the device of the CPU anchors.
std::string opencv_cpu_device();

// Measures `identity` with `make` and appends it; an Error (or OpenCV exception) skips the row with a line.
void add_row(const StageContext& ctx, std::vector<BenchRow>& rows, BenchRow identity, const JobFactory& make);
// add_row for every device of the run, its job made by `make` on that device.
void add_device_rows(const StageContext& ctx, std::vector<BenchRow>& rows, const std::string& stage, int width,
                     int height, const std::string& variant, const DeviceJobMaker& make,
                     const std::string& impl_suffix = {});

}  // namespace aquavis::bench
