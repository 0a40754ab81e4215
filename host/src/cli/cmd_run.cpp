// aquavis run [INPUT]: the main job. With no INPUT it runs on the built-in synthetic underwater scene.
// For now the job is enhancement; detection and tracking extend it (issues 3, 4, 6).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <vector>

#include "aquavis/enhancer.hpp"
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
    auto dev = device.open();
    FrameEnhancer enhancer(*dev, params);
    auto sink = io::open_sink(output, io::MediaKind::folder, 0);
    const std::optional<int> total = scene ? std::optional<int>(scene->params().frames) : source->frame_count();
    Progress progress(frames > 0 && total ? std::min(*total, frames) : total, !quiet);
    std::vector<double> ms;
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
      const auto t0 = std::chrono::steady_clock::now();
      io::Frame out{enhancer.enhance(frame->image.view()), frame->name, i};
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      sink->write(out);
      progress.tick();
    }
    progress.done();
    sink->close();
    if (ms.empty()) throw Error(ErrorKind::io, "the input gave no frames");
    std::vector<double> sorted = ms;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];
    std::cout << "run: " << ms.size() << " frames enhanced on " << describe(dev->info()) << "\n"
              << "run: MSRCR median " << median << " ms/frame (" << 1000.0 / median << " fps), frames in " << output << "/\n";
  }
};

}  // namespace

void add_run_command(CLI::App& app) {
  auto state = std::make_shared<RunCommand>();
  auto* cmd = app.add_subcommand("run", "the main job; with no INPUT, on the built-in synthetic underwater scene");
  cmd->add_option("INPUT", state->input, "image, folder of images or video (default: the synthetic scene)");
  cmd->add_option("-o,--output", state->output, "folder for the enhanced frames")->capture_default_str();
  cmd->add_option("--frames", state->frames, "stop after this many frames")->check(CLI::NonNegativeNumber);
  cmd->add_flag("-q,--quiet", state->quiet, "no progress line");
  state->msrcr.add_to(*cmd);
  state->device.add_to(*cmd);
  cmd->callback([state] { state->run(); });
}

}  // namespace aquavis::cli
