// Orchestration of `aquavis bench`: check the options, run the setup probes (child processes, before this
// process touches a driver), open the devices once, run each stage from the stage table, then fill every
// row's ratio to its stage's anchor at the same input.
#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "aquavis/bench/bench.hpp"
#include "aquavis/error.hpp"
#include "anchor_background.hpp"
#include "setup_probe.hpp"
#include "stages.hpp"

namespace aquavis::bench {
namespace {

std::string known_list() {
  std::string s;
  for (const auto& stage : stage_table()) s += (s.empty() ? "" : ", ") + std::string(stage.name);
  return s;
}

void check_options(const BenchOptions& o) {
  auto bad = [](const std::string& m) { throw Error(ErrorKind::invalid_argument, "bench: " + m); };
  if (o.stages.empty()) bad("no stage requested (known stages: " + known_list() + ", or all)");
  for (const auto& name : o.stages)
    if (name != "all" && !find_stage(name)) bad("unknown stage '" + name + "' (known stages: " + known_list() + ", or all)");
  if (o.sizes.empty()) bad("no image size requested");
  for (const auto& [w, h] : o.sizes)
    if (w < 1 || h < 1 || w > 16384 || h > 16384)
      bad("image size " + std::to_string(w) + "x" + std::to_string(h) + " is outside 1x1..16384x16384");
  if (!std::isfinite(o.min_seconds) || o.min_seconds < 0 || o.min_seconds > 3600)
    bad("min seconds must be in 0..3600");
  if (o.min_frames < 1) bad("min frames must be >= 1");
  if (o.warmup_frames < 0) bad("warm-up frames must be >= 0");
  if (o.max_frames < 1) bad("max frames must be >= 1");
  if (o.min_frames > o.max_frames) bad("min frames must be <= max frames");
  validate(o.msrcr);
}

std::vector<Backend> requested_backends(const BenchOptions& o) {
  std::vector<Backend> list;
  for (Backend b : o.backends.empty() ? std::vector<Backend>{Backend::cpu, Backend::vulkan, Backend::opencl} : o.backends)
    if (std::find(list.begin(), list.end(), b) == list.end()) list.push_back(b);
  return list;
}

std::vector<BenchDevice> open_devices(const BenchOptions& o, const StageContext& say) {
  std::vector<BenchDevice> devices;
  for (Backend b : requested_backends(o)) {
    const std::string name(to_string(b));
    std::vector<DeviceInfo> infos;
    try {
      infos = enumerate_devices(b);
    } catch (const std::exception& e) {
      say.say("skipping backend " + name + ": " + e.what());
      continue;
    }
    if (infos.empty()) say.say("skipping backend " + name + ": no devices found");
    for (const auto& info : infos) {
      try {
        devices.push_back({info, open_device(b, info.index, DeviceOptions::from_environment())});
      } catch (const std::exception& e) {
        say.say(fmt::format("skipping device {}:{} ({}): {}", name, info.index, info.name, e.what()));
      }
    }
  }
  return devices;
}

void fill_ratios(std::vector<BenchRow>& rows, std::size_t first, std::string_view anchor_impl) {
  for (std::size_t i = first; i < rows.size(); ++i) {
    BenchRow& row = rows[i];
    row.ratio_to_anchor = 0;
    for (std::size_t j = first; j < rows.size(); ++j) {
      const BenchRow& a = rows[j];
      if (a.impl == anchor_impl && a.stage == row.stage && a.variant == row.variant && a.width == row.width &&
          a.height == row.height) {
        if (row.median_ms > 0) row.ratio_to_anchor = a.median_ms / row.median_ms;
        break;
      }
    }
  }
}

}  // namespace

std::vector<std::string> known_stages() {
  std::vector<std::string> names;
  for (const auto& s : stage_table()) names.emplace_back(s.name);
  return names;
}

BenchResults run(const BenchOptions& requested, const std::function<void(const std::string&)>& progress) {
  check_options(requested);
  BenchOptions options = requested;
  if (std::find(options.stages.begin(), options.stages.end(), "all") != options.stages.end())
    options.stages = known_stages();
  BenchResults results;
  results.load_at_start = load_average();
  // The probes fork first: a child must not inherit a driver this process has started.
  if (options.setup_probes) results.setups = probe_setups(options, requested_backends(options), progress);
  std::vector<BenchDevice> devices;
  SceneFrames frames;
  const StageContext ctx{options, devices, progress, frames};
  devices = open_devices(options, ctx);
  point_opencv_at_cpu_opencl(ctx);
  for (const auto& name : options.stages) {
    const StageEntry& stage = *find_stage(name);
    const std::size_t first = results.rows.size();
    auto stage_rows = stage.run(ctx);
    results.rows.insert(results.rows.end(), std::make_move_iterator(stage_rows.begin()),
                        std::make_move_iterator(stage_rows.end()));
    fill_ratios(results.rows, first, stage.anchor_impl);
  }
  results.load_at_end = load_average();
  return results;
}

}  // namespace aquavis::bench
