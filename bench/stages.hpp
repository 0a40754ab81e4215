// The stage table: stage name -> runner. Adding a stage (gmm, detect, track, xcorr, pipeline) is one
// runner function in its own stage_<name>.cpp plus one line in stages.cpp.
#pragma once
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "aquavis/bench/bench.hpp"
#include "aquavis/device.hpp"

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
  void say(const std::string& line) const {
    if (progress) progress(line);
  }
};

// Returns the stage's rows: for each size, the anchor row first (when options.include_anchor), then
// one row per device. A device that fails is skipped with a progress line; ratio_to_anchor is left 0
// (the orchestration fills it from the rows whose impl is the stage's anchor).
using StageRunner = std::vector<BenchRow> (*)(const StageContext& context);

struct StageEntry {
  std::string_view name;
  std::string_view anchor_impl;  // impl name of the stage's anchor rows
  StageRunner run;
};

std::span<const StageEntry> stage_table();
const StageEntry* find_stage(std::string_view name);  // nullptr when unknown

// The runners, one per stage_<name>.cpp.
std::vector<BenchRow> run_enhance(const StageContext& context);
std::vector<BenchRow> run_gmm(const StageContext& context);
std::vector<BenchRow> run_detect(const StageContext& context);
std::vector<BenchRow> run_track(const StageContext& context);

}  // namespace aquavis::bench
