// The stage table: stage name -> runner. Adding a stage (xcorr, track siam, ...) is one file
// bench/stage_<name>.cpp that defines `StageEntry <name>_stage()`, plus its declaration and its entry in
// bench/stages.cpp and its file in bench/CMakeLists.txt. The file's runner measures, for each size (and
// variant), the anchors (add_row) and every device (add_device_rows); its setup probe names the job
// whose creation is timed cold and warm.
#pragma once
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "aquavis/bench/bench.hpp"
#include "aquavis/device.hpp"
#include "measure.hpp"
#include "scene_frames.hpp"

namespace aquavis::bench {

// A device opened once by the orchestration and shared by every stage.
struct BenchDevice {
  DeviceInfo info;
  std::unique_ptr<Device> device;
};

struct StageContext {
  const BenchOptions& options;
  std::vector<BenchDevice>& devices;
  const std::function<void(const std::string&)>& progress;
  SceneFrames& frames;  // the synthetic scene's frames, made once per size for every stage
  LoopSettings loop() const { return LoopSettings::from(options); }
  void say(const std::string& line) const {
    if (progress) progress(line);
  }
};

// Returns the stage's rows: for each size, the anchor rows first (when options.include_anchor), then
// one row per device. A device that fails is skipped with a progress line; ratio_to_anchor is left 0
// (the orchestration fills it from the rows whose impl is the stage's anchor).
using StageRunner = std::vector<BenchRow> (*)(const StageContext& context);

// What a setup probe times: the job of one variant at one size, made on a freshly opened device.
struct SetupJob {
  std::string variant;
  DeviceJobMaker make;
};
using SetupProbe = SetupJob (*)(const BenchOptions& options, int width, int height);

struct StageEntry {
  std::string_view name;
  std::string_view anchor_impl;  // impl name of the stage's anchor rows
  StageRunner run;
  SetupProbe setup = nullptr;    // nullptr: no setup probe for this stage
};

std::span<const StageEntry> stage_table();
const StageEntry* find_stage(std::string_view name);  // nullptr when unknown

}  // namespace aquavis::bench
