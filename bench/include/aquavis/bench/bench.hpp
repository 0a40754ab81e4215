// The benchmark harness behind `aquavis bench`: times each stage on every requested device against a
// plain OpenCV anchor, in one run, and reports the rows as an aligned table, JSON, markdown and a plot.
//
// One row = one stage x one implementation (device or anchor) x one input (size, variant). Each row's
// setup (plan, pipeline or program creation plus the first frame) is timed apart; then warm-up frames;
// then timed frames until both min_frames and min_seconds are reached (at most max_frames), so a row's
// frame count adapts to its speed. A frame's wall time on a device covers upload + enqueue + download +
// stream finish (the wait included); its device time, upload and download come from the stream's
// timestamps / profiling events where the stage owns the stream.
//
// Setup probes report creation apart from the steady state, cold and warm: each runs in a child process
// forked before this process touches any driver, with aquavis's caches (Vulkan pipeline cache, OpenCL
// program binaries) and the drivers' own caches pointed at an empty private folder (cold), then again in
// a second child on the same folder (warm: a second launch of the program).
#pragma once
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "aquavis/device.hpp"
#include "aquavis/msrcr_params.hpp"

namespace aquavis::bench {

struct BenchOptions {
  std::vector<std::string> stages{"enhance", "gmm", "detect", "track", "pipeline"};  // see known_stages()
  std::vector<Backend> backends;  // empty = every available backend
  std::vector<std::pair<int, int>> sizes{{320, 240}, {640, 480}, {1280, 720}, {1920, 1080}};  // width, height
  MsrcrParams msrcr;              // the enhance stage's parameters
  // The time budget of a row: timed frames last at least min_seconds and number at least min_frames
  // (for a stable median), at most max_frames. With the defaults a full run of every stage, backend and
  // size takes ~6-8 min on a 2-core VM with lavapipe (its 1920x1080 rows take ~1 s a frame).
  double min_seconds = 1.0;
  int min_frames = 10;
  int max_frames = 2000;
  // Untimed frames after the setup frame: up to warmup_frames, stopping early (after at least one) once
  // they have taken a quarter of min_seconds, so that slow rows do not spend seconds warming up.
  int warmup_frames = 3;
  bool include_anchor = true;  // time the OpenCV anchor of each stage
  bool setup_probes = true;    // cold/warm creation of each stage on each GPU-API backend (child processes)
};

// Median device time of one recorded step (kernel or transfer) per frame, or for pipeline rows the
// median wall time of one pipeline stage per frame.
struct StepTime {
  std::string name;
  double median_ms = 0;
};

struct BenchRow {
  std::string stage;
  std::string impl;     // cpu | vulkan | opencl (+ _fct for track) | the anchor's name (opencv_...)
  std::string variant;  // the stage's input when it has several: grey | colour; enhance+detect | enhance+track
  std::string device;   // device name; for an anchor "OpenCV <version> CPU, <n> threads" (or its OpenCL device)
  bool software = false;  // a CPU-emulated device (lavapipe, PoCL, the CPU backend)
  int width = 0, height = 0;
  int frames = 0;         // timed frames (adaptive: see BenchOptions)
  int warmup_frames = 0;  // untimed frames run after the setup frame
  double median_ms = 0, p95_ms = 0, p99_ms = 0;  // per-frame wall time
  double fps = 0;                                // 1000 / median_ms
  double ratio_to_anchor = 0;                    // anchor median / this median (> 1 = faster); 0 when no anchor
  // Vulkan/OpenCL rows whose stage owns the stream: median per frame of the sum of the step times, of the
  // "upload" steps and of the "download" steps (device timestamps / profiling events); absent otherwise.
  std::optional<double> device_ms, upload_ms, download_ms;
  std::vector<StepTime> steps;  // per-step medians (see StepTime), in first-seen order
  double setup_ms = 0;  // creation + first frame in this run (caches as this machine has them)
};

// Creation of one stage on one device, apart from the steady state (see the header comment).
struct SetupRow {
  std::string stage, variant, impl, device;
  bool software = false;
  int width = 0, height = 0;
  double cold_open_ms = 0, cold_setup_ms = 0;  // open_device; creation + first frame; empty caches
  double warm_open_ms = 0, warm_setup_ms = 0;  // the same in a second process, caches filled by the first
  std::string error;                           // non-empty when a probe failed (then the times are 0)
};

// A speed target of an issue, checked on the rows of the run.
struct TargetCheck {
  std::string issue, target;  // "issue 3", "CPU GMM >= 3x bgsegm MOG at 640x480 grey"
  std::string measured;       // "4.6x (0.851 ms vs 3.90 ms)"; "not measured" when the rows are missing
  std::optional<bool> met;    // nullopt when not measured
};

struct BenchResults {
  std::vector<BenchRow> rows;
  std::vector<SetupRow> setups;
  // The machine's 1-minute load average (/proc/loadavg) when the run started and ended; -1 when unknown.
  // Above the core count, other work was competing for the CPU and the rows are noisy.
  double load_at_start = -1, load_at_end = -1;
};

struct MachineInfo {
  std::string cpu_model;
  int cores = 0;
  std::uint64_t memory_bytes = 0;
  std::string os, kernel, compiler, opencv_version, aquavis_commit;  // commit "-dirty" when the tree was
  std::vector<DeviceInfo> devices;
  // The environment variables that change what is measured (OMP_*, GOMP_*, OPENCV_*, POCL_*, VK_*, LP_*,
  // MESA_*, AQUAVIS_*, CUDA_*), name and value, sorted.
  std::vector<std::pair<std::string, std::string>> environment;
};

// The 1-minute load average from /proc/loadavg, or -1.
double load_average();

// Names of the stages run() accepts, in table order.
std::vector<std::string> known_stages();

// CPU model, cores, memory, OS, compiler, OpenCV version, aquavis commit, and every device found.
MachineInfo describe_machine();

// Runs every requested stage. Throws Error(invalid_argument) for an unknown stage (naming it and the
// known ones) or bad options, before anything is timed. Backends or devices that fail to enumerate, open
// or run are skipped with a progress message. `progress` may be empty. With options.setup_probes the
// probes fork first: call run() before this process has opened a Vulkan or OpenCL device.
BenchResults run(const BenchOptions& options, const std::function<void(const std::string&)>& progress = {});

// The speed targets of the kernel and pipeline issues, checked on `rows`.
std::vector<TargetCheck> check_targets(const std::vector<BenchRow>& rows);

// Aligned tables: the machine lines, the rows (stage, impl, device, input, frames, median, p95, p99, fps,
// x anchor, device, upload, download, setup ms), the setup probes and the targets.
void print_table(std::ostream& out, const MachineInfo& machine, const BenchResults& results,
                 const BenchOptions& options);
// {"machine": {...}, "settings": {...}, "results": [{"stage", "impl", "variant", "device", "software", "width",
//  "height", "frames", "warmup_frames", "median_ms", "p95_ms", "p99_ms", "fps", "ratio_to_anchor", "device_ms",
//  "upload_ms", "download_ms" (null when absent), "steps": [{"name", "median_ms"}], "setup_ms"}],
//  "setup": [{"stage", "variant", "impl", "device", "software", "width", "height", "cold": {"open_ms", "setup_ms"},
//  "warm": {...}, "error"}], "targets": [{"issue", "target", "measured", "met" (null: not measured)}]}
nlohmann::json to_json(const MachineInfo& machine, const BenchResults& results, const BenchOptions& options);
// The machine lines and markdown tables of the rows, the setup probes and the targets.
std::string to_markdown(const MachineInfo& machine, const BenchResults& results, const BenchOptions& options);
// Frames/s by stage and backend on a log scale, one panel per stage (and variant), sizes along x, the
// anchors dashed; drawn with OpenCV and written as PNG. Throws Error(io) when the file cannot be written.
void write_plot(const std::string& path, const MachineInfo& machine, const std::vector<BenchRow>& rows);

}  // namespace aquavis::bench
