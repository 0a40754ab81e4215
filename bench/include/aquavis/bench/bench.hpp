// The benchmark harness behind `aquavis bench`: times each stage on every requested device against a
// plain OpenCV anchor, and reports the rows as an aligned table, JSON or markdown. No extra dependencies.
//
// One row = one stage x one implementation (device or anchor) x one image size. Each row's setup (plan,
// pipeline or program creation plus the first frame) is timed apart; then warm-up frames; then timed
// frames until both min_frames and min_seconds are reached (at most max_frames). A frame's wall time on a
// device covers upload + enqueue + download + stream finish (the wait included).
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
  std::vector<std::string> stages{"enhance"};       // see known_stages()
  std::vector<Backend> backends;                     // empty = every available backend
  std::vector<std::pair<int, int>> sizes{{320, 240}, {640, 480}};  // width, height
  MsrcrParams msrcr;                                 // the enhance stage's parameters
  double min_seconds = 1.0;                          // timed frames last at least this long...
  int min_frames = 15;                               // ...and number at least this many
  int warmup_frames = 3;                             // untimed frames after the setup frame
  bool include_anchor = true;                        // time the OpenCV anchor of each stage
  int max_frames = 2000;                             // cap on timed frames per row
};

struct BenchRow {
  std::string stage;
  std::string impl;     // cpu | vulkan | opencl | the anchor's name (enhance: opencv_gaussianblur_msrcr)
  std::string variant;  // the stage's input, when it has several: "grey" | "colour" (gmm, detect); else ""
  std::string device;   // device name; for the anchor "OpenCV <version> CPU, <n> threads"
  bool software = false;  // a CPU-emulated device (lavapipe, PoCL, the CPU backend)
  int width = 0, height = 0;
  int frames = 0;       // timed frames
  double median_ms = 0, p95_ms = 0;  // per-frame wall time
  double fps = 0;                    // 1000 / median_ms
  double ratio_to_anchor = 0;        // anchor median / this median (> 1 = faster); 0 when no anchor
  std::optional<double> device_ms;   // median device time per frame from stream timings (Vulkan/OpenCL)
  double setup_ms = 0;               // first-frame cost: plan/pipeline/program creation + first run
};

struct MachineInfo {
  std::string cpu_model;
  int cores = 0;
  std::uint64_t memory_bytes = 0;
  std::string os, compiler, opencv_version, aquavis_commit;
  std::vector<DeviceInfo> devices;
};

// Names of the stages run() accepts, in table order.
std::vector<std::string> known_stages();

// CPU model, cores, memory, OS, compiler, OpenCV version, aquavis commit, and every device found.
MachineInfo describe_machine();

// Runs every requested stage. Throws Error(invalid_argument) for an unknown stage (naming it and the
// known ones) or bad options, before anything is timed. Backends or devices that fail to enumerate, open
// or run are skipped with a progress message. `progress` may be empty.
std::vector<BenchRow> run(const BenchOptions& options,
                          const std::function<void(const std::string&)>& progress = {});

// Aligned table: stage, impl, device (software flagged), size, median ms, p95 ms, fps, x anchor,
// device ms, setup ms; the machine lines above it.
void print_table(std::ostream& out, const MachineInfo& machine, const std::vector<BenchRow>& rows);
// {"machine": {...}, "results": [{"stage", "impl", "variant", "device", "software", "width", "height", "frames",
//  "median_ms", "p95_ms", "fps", "ratio_to_anchor", "device_ms" (null when absent), "setup_ms"}]}
nlohmann::json to_json(const MachineInfo& machine, const std::vector<BenchRow>& rows);
// The machine lines and a markdown table of the rows.
std::string to_markdown(const MachineInfo& machine, const std::vector<BenchRow>& rows);

}  // namespace aquavis::bench
