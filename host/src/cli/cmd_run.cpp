// aquavis run [INPUT]: the main job -- enhance, detect in the idle mode, track, fall back (aquavis::Pipeline).
// With no INPUT it runs on the built-in synthetic underwater scene and scores itself against the scene's
// known fish box. JSON lines (--json) are flushed per frame; a summary ends the run.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <vector>

#include <fstream>
#include <nlohmann/json.hpp>

#include "aquavis/pipeline.hpp"
#include "aquavis/error.hpp"
#include "aquavis/io.hpp"
#include "aquavis/synthetic_scene.hpp"
#include "cli_common.hpp"
#include "enhance_options.hpp"

namespace aquavis::cli {
namespace {

struct RunCommand {
  std::string input;
  std::string output = "aquavis-run";
  std::string json;
  int frames = 0;
  bool quiet = false;
  EnhanceOptions msrcr;
  DeviceOptions device;

  void run() const {
    const MsrcrParams params = msrcr.params();
    std::unique_ptr<io::FrameSource> source;
    std::optional<SyntheticScene> scene;
    if (input.empty()) {
      SyntheticSceneParams sp;
      if (frames > 0) sp.frames = frames;
      scene.emplace(sp);
      spdlog::info("input: built-in synthetic underwater scene, {}x{}, {} frames", sp.width, sp.height, sp.frames);
    } else {
      source = io::open_source(input);
    }
    std::ofstream json_out;
    if (!json.empty()) {
      json_out.open(json);
      if (!json_out) throw Error(ErrorKind::io, json + ": cannot write");
    }
    auto dev = device.open();
    PipelineParams pp;
    pp.msrcr = params;
    Pipeline pipeline(*dev, pp);
    auto sink = io::open_sink(output, io::MediaKind::folder, 0);
    const std::optional<int> total = scene ? std::optional<int>(scene->params().frames) : source->frame_count();
    Progress progress(frames > 0 && total ? std::min(*total, frames) : total, !quiet);
    std::vector<double> enhance_ms, detect_ms, track_ms, total_ms;
    int mode_changes = 0, detected_frames = 0, found = 0, tracked = 0;
    double track_iou = 0;
    PipelineMode last_mode = PipelineMode::detect;
    const auto started = std::chrono::steady_clock::now();
    for (int i = 0;; ++i) {
      if (frames > 0 && i >= frames) break;
      std::optional<io::Frame> frame;
      if (scene) {
        if (i >= scene->params().frames) break;
        char name[32];
        std::snprintf(name, sizeof name, "frame_%06d.png", i + 1);
        frame = io::Frame{scene->frame(i), name, i};
      } else {
        frame = source->next();
        if (!frame) break;
      }
      const double t = scene ? i / scene->params().fps : double(i);
      const PipelineFrame r = pipeline.process(frame->image.view(), t);
      if (pp.enhance) enhance_ms.push_back(r.enhance_ms);
      if (r.detected) detect_ms.push_back(r.detect_ms);
      if (r.track) track_ms.push_back(r.track_ms);
      total_ms.push_back(r.total_ms);
      mode_changes += pipeline.mode() != last_mode;
      last_mode = pipeline.mode();
      if (scene) {  // accuracy against the fish's known box
        const Box truth = scene->target_box(i);
        if (r.detected) {
          ++detected_frames;
          for (const auto& reg : r.regions) found += iou(reg.box, truth) > 0.3 ? 1 : 0;
        }
        if (r.track && r.track->state != TrackState::lost) {
          ++tracked;
          track_iou += iou(r.track->box, truth);
        }
      }
      if (json_out.is_open()) {
        nlohmann::json line{{"frame", i + 1}, {"t", t}, {"mode", std::string(to_string(r.mode))},
                            {"regions", nlohmann::json::array()}, {"track", nullptr},
                            {"ms", {{"enhance", r.enhance_ms}, {"detect", r.detect_ms}, {"track", r.track_ms}, {"total", r.total_ms}}}};
        for (const auto& reg : r.regions)
          line["regions"].push_back({{"box", {reg.box.x, reg.box.y, reg.box.w, reg.box.h}}, {"area", reg.area}});
        if (r.track)
          line["track"] = {{"box", {r.track->box.x, r.track->box.y, r.track->box.w, r.track->box.h}},
                           {"state", std::string(to_string(r.track->state))}, {"score", r.track->score}};
        line["guidance"] = nullptr;
        if (r.guidance)
          line["guidance"] = {{"offset", {r.guidance->offset_x, r.guidance->offset_y}},
                              {"size_ratio", r.guidance->size_ratio},
                              {"command", std::string(to_string(r.guidance->command))}};
        json_out << line.dump() << "\n" << std::flush;
      }
      // The enhanced frame is what the stages saw; written for inspection.
      if (pp.enhance) sink->write(io::Frame{pipeline.last_enhanced(), frame->name, i});
      progress.tick();
    }
    progress.done();
    sink->close();
    if (total_ms.empty()) throw Error(ErrorKind::io, "the input gave no frames");
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    auto pct = [](std::vector<double> v, double q) {
      if (v.empty()) return 0.0;
      std::sort(v.begin(), v.end());
      return v[std::min(v.size() - 1, std::size_t(q * double(v.size())))];
    };
    std::cout << "run: " << total_ms.size() << " frames on " << describe(dev->info()) << ", " << double(total_ms.size()) / seconds
              << " fps end to end, " << mode_changes << " mode changes\n";
    for (const auto& [name, v] : {std::pair{"enhance", &enhance_ms}, std::pair{"detect", &detect_ms}, std::pair{"track", &track_ms},
                                  std::pair{"total", &total_ms}})
      std::cout << "run: " << name << " ms p50 " << pct(*v, 0.5) << " p95 " << pct(*v, 0.95) << " p99 " << pct(*v, 0.99) << " ("
                << v->size() << " frames)\n";
    if (scene)
      std::cout << "run: accuracy on the synthetic scene: the fish among the regions on " << found << " of " << detected_frames
                << " detection frames; tracked on " << tracked << " frames, mean IoU " << (tracked ? track_iou / tracked : 0.0) << "\n";
  }
};

}  // namespace

void add_run_command(CLI::App& app) {
  auto state = std::make_shared<RunCommand>();
  auto* cmd = app.add_subcommand("run", "the main job: enhance, detect, track; with no INPUT, on the built-in synthetic underwater scene");
  cmd->add_option("INPUT", state->input, "image, folder of images or video (default: the synthetic scene)");
  cmd->add_option("-o,--output", state->output, "folder for the enhanced frames")->capture_default_str();
  cmd->add_option("--json", state->json, "JSON lines, one per frame: frame, t, mode, regions, track, stage ms");
  cmd->add_option("--frames", state->frames, "stop after this many frames")->check(CLI::NonNegativeNumber);
  cmd->add_flag("-q,--quiet", state->quiet, "no progress line");
  state->msrcr.add_to(*cmd);
  state->device.add_to(*cmd);
  cmd->callback([state] { state->run(); });
}

}  // namespace aquavis::cli
