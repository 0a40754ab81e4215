// aquavis run [INPUT]: the main job -- enhance, detect in the idle mode, track, fall back (aquavis::Pipeline).
// INPUT is a video, an image sequence, a V4L2 camera or a network stream; with none it runs on the
// built-in synthetic underwater scene and scores itself against the scene's known fish box. The
// configuration is the defaults, then --config FILE.yaml, then the options. JSON lines are flushed per
// frame; a summary ends every run, also one stopped by Ctrl-C, a lost input or an error. With a stereo
// source (--right or --side-by-side) the pipeline runs on the (rectified) left frames and the JSON lines
// add each box's range and the altitude.
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <iostream>
#include <optional>
#include <thread>
#include <tuple>

#include "aquavis/config.hpp"
#include "aquavis/error.hpp"
#include "aquavis/io.hpp"
#include "aquavis/pipeline.hpp"
#include "aquavis/synthetic_scene.hpp"
#include "cli_common.hpp"
#include "detect_options.hpp"
#include "enhance_options.hpp"
#include "frame_loop.hpp"
#include "key_options.hpp"
#include "run_outputs.hpp"
#include "run_stereo.hpp"
#include "run_summary.hpp"
#include "track_options.hpp"

namespace aquavis::cli {
namespace {

// The synthetic scene as a frame source: t = index / the scene's frame rate.
class SceneSource final : public io::FrameSource {
 public:
  explicit SceneSource(const SyntheticSceneParams& p) : scene_(p) {}
  io::MediaKind kind() const override { return io::MediaKind::video; }
  std::optional<int> frame_count() const override { return scene_.params().frames; }
  double fps() const override { return scene_.params().fps; }
  std::optional<io::Frame> next() override {
    if (index_ >= scene_.params().frames) return std::nullopt;
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.png", index_ + 1);
    io::Frame f{scene_.frame(index_), name, index_, index_ / scene_.params().fps};
    ++index_;
    return f;
  }
  const SyntheticScene& scene() const { return scene_; }

 private:
  SyntheticScene scene_;
  int index_ = 0;
};

// How often the fish was found, and how well it was tracked, against the scene's truth.
struct SceneScore {
  int detection_frames = 0, found = 0, tracked = 0;
  double iou_sum = 0;
  void add(const PipelineFrame& r, const Box& truth) {
    if (r.detected) {
      ++detection_frames;
      for (const auto& reg : r.regions) found += iou(reg.box, truth) > 0.3 ? 1 : 0;
    }
    if (r.track && r.track->state != TrackState::lost) {
      ++tracked;
      iou_sum += iou(r.track->box, truth);
    }
  }
};

// "160x120" -> {160, 120}; 16..8192 per side, as `aquavis scene` takes them.
std::pair<int, int> parse_scene_size(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || x != 'x' || w < 16 || h < 16 || w > 8192 || h > 8192)
    throw Error(ErrorKind::invalid_argument, "--scene-size '" + text + "': expected WIDTHxHEIGHT, 16 to 8192 each (e.g. 160x120)");
  return {w, h};
}

struct RunCommand {
  std::string input, config;
  RunOutputPaths outputs;
  int frames = 0;
  std::string scene_size;  // WxH of the synthetic scene; empty: its default
  double sequence_fps = 0, open_timeout_s = 10, read_timeout_s = 10, reconnect_delay_s = 1;
  int reconnect_attempts = 0;
  bool quiet = false;
  std::vector<std::string> sets;
  EnhanceOptions enhance;
  DetectOptions detect;
  TrackOptions track;
  KeyOptions pipeline_keys;
  DeviceOptions device;
  StereoOptions stereo;

  // The defaults, then the file, then the options (in the order enhance, detect, track, pipeline, --set).
  PipelineParams params() const {
    PipelineParams p = config.empty() ? PipelineParams{} : load_config(config);
    enhance.apply(p);
    detect.apply(p);
    track.apply(p);
    pipeline_keys.apply(p);
    apply_set_options(sets, p);
    try {
      validate(p);
    } catch (const Error& e) {
      throw Error(ErrorKind::invalid_argument, (config.empty() ? std::string("the options") : config + " with the options") + ": " + e.what());
    }
    p.detect.download_mask = !outputs.masks.empty();  // the mask's download is only for --masks
    return p;
  }

  std::unique_ptr<io::FrameSource> open_input() const {
    auto source = open_one(input);
    if (!stereo.enabled()) return source;
    std::unique_ptr<io::FrameSource> right;
    if (!stereo.right.empty()) right = open_one(stereo.right);
    spdlog::info("stereo source: {}", stereo.describe(input));
    return std::make_unique<StereoPairSource>(std::move(source), std::move(right), stereo.right);
  }

  std::unique_ptr<io::FrameSource> open_one(const std::string& path) const {
    if (path.empty()) {
      SyntheticSceneParams sp;
      if (frames > 0) sp.frames = frames;
      if (!scene_size.empty()) std::tie(sp.width, sp.height) = parse_scene_size(scene_size);
      spdlog::info("input: built-in synthetic underwater scene, {}x{}, {} frames", sp.width, sp.height, sp.frames);
      return std::make_unique<SceneSource>(sp);
    }
    io::SourceOptions so;
    so.sequence_fps = sequence_fps;
    so.open_timeout = std::chrono::milliseconds(std::llround(open_timeout_s * 1000));
    so.read_timeout = std::chrono::milliseconds(std::llround(read_timeout_s * 1000));
    so.reconnect_attempts = reconnect_attempts;
    so.reconnect_delay = std::chrono::milliseconds(std::llround(reconnect_delay_s * 1000));
    so.allow_size_change = true;  // handled here: the pipeline restarts at the new size
    auto source = io::open_source(path, so);
    spdlog::info("input: {} {}{}", io::to_string(source->kind()), path,
                 source->frame_count() ? ", " + std::to_string(*source->frame_count()) + " frames" : std::string());
    return source;
  }

  void run() const {
    const PipelineParams pp = params();  // a bad configuration fails before anything is opened
    stereo.check(!input.empty());
    if (!scene_size.empty() && !input.empty()) throw Error(ErrorKind::invalid_argument, "--scene-size is for the synthetic scene (no INPUT)");
    if (pp.guidance.range_setpoint > 0 && !stereo.enabled())
      spdlog::warn("guidance.range_setpoint is {} but the input is not a stereo source: guidance holds the box size", pp.guidance.range_setpoint);
    // Declared before everything that holds images on it (the rectifier, the pipeline), so destroyed after
    // them: a CPU image returns its bytes to the device's memory budget when it goes.
    std::unique_ptr<Device> dev;
    const auto geometry = stereo.enabled() ? std::make_unique<StereoGeometry>(stereo) : nullptr;  // reads the rig
    auto source = open_input();
    auto* scene = dynamic_cast<SceneSource*>(source.get());
    auto* pairs = dynamic_cast<StereoPairSource*>(source.get());
    const double out_fps = source->fps() > 0 ? source->fps() : sequence_fps;
    RunOutputs out(outputs, out_fps);
    dev = device.open();
    auto start_pipeline = [&] {
      auto p = std::make_unique<Pipeline>(*dev, pp);
      detect.apply_roi(*p);
      return p;
    };
    std::unique_ptr<Pipeline> pipeline = start_pipeline();
    spdlog::info("tracker: {}", pipeline->tracker_name());
    // With --reconnect a device fault on a frame (ErrorKind device or timeout: a failed allocation, submit,
    // wait or build) is taken as transient: the device is opened again, the pipeline restarted (detect
    // mode), and the same frame processed again, up to --reconnect times in a row. Nothing of the failed
    // frame was written, so the outputs stay one line per frame.
    int device_reopens = 0;
    auto reopen_device = [&] {
      auto fresh = device.open();  // first: should it fail, the old device is still there for the summary
      pipeline.reset();            // everything made on the old device goes before it does
      if (geometry) geometry->release_device();
      dev = std::move(fresh);
      pipeline = start_pipeline();
    };
    auto with_device_recovery = [&](int number, const std::function<void()>& process) {
      for (int attempt = 0;; ++attempt) {
        try {
          if (attempt > 0) reopen_device();
          process();
          return;
        } catch (const Error& e) {
          const bool device_fault = e.kind() == ErrorKind::device || e.kind() == ErrorKind::timeout;
          if (!device_fault || attempt >= reconnect_attempts) throw;
          ++device_reopens;
          spdlog::warn("frame {}: device fault: {}; reopening the device and restarting the pipeline in detect mode (attempt {} of {}, "
                       "--reconnect)",
                       number, e.what(), attempt + 1, reconnect_attempts);
          if (reconnect_delay_s > 0) std::this_thread::sleep_for(std::chrono::milliseconds(std::llround(reconnect_delay_s * 1000)));
        }
      }
    };

    RunStats stats;
    SceneScore score;
    std::optional<ImageDesc> size;
    const auto started = std::chrono::steady_clock::now();
    FrameHandlers handlers;
    std::function<void(int, const io::Frame&)> process_frame;  // one frame through the pipeline to the outputs
    handlers.on_frame = [&](const FrameSlot& slot) {
      if (!slot.frame) return;  // a corrupt file: no line; the next line's frame number and t keep its slot
      const io::Frame& frame = *slot.frame;
      if (size && !(frame.image.desc == *size)) {
        if (!detect.roi_file.empty())
          throw Error(ErrorKind::invalid_argument, "frame " + std::to_string(slot.number) + " is " + to_string(frame.image.desc) +
                                                       " but the input was " + to_string(*size) + " and --roi is for that size");
        spdlog::warn("frame {} is {} but the input was {} until now: restarting the pipeline at the new size (detect mode)", slot.number,
                     to_string(frame.image.desc), to_string(*size));
        ++stats.size_changes;
        pipeline = start_pipeline();
      }
      size = frame.image.desc;
      with_device_recovery(slot.number, [&] { process_frame(slot.number, frame); });
    };
    process_frame = [&](int number, const io::Frame& frame) {
      if (!pairs) {
        const PipelineFrame r = pipeline->process(frame.image.view(), frame.t);
        stats.add(r, pipeline->mode(), pp.enhance);
        if (scene) score.add(r, scene->scene().target_box(frame.index));
        out.write(number, frame, r, *pipeline);
        return;
      }
      // The rectified left frame is what the stages, the disparity and the outputs see, so that every
      // box and its range are in the same pixels.
      io::Frame rectified;
      ConstImageView right = pairs->right_image().view();
      HostImage right_rectified;
      if (geometry->rectifies()) {
        rectified = io::Frame{HostImage{}, frame.name, frame.index, frame.t};
        std::tie(rectified.image, right_rectified) = geometry->rectify(*dev, frame.image.view(), right);
        right = right_rectified.view();
      }
      const io::Frame& left = geometry->rectifies() ? rectified : frame;
      if (!pipeline->has_stereo()) pipeline->set_stereo(geometry->q(left.image.desc.width, left.image.desc.height));
      const PipelineFrame r = pipeline->process(left.image.view(), right, frame.t);
      stats.add(r, pipeline->mode(), pp.enhance);
      out.write(number, left, r, *pipeline);
    };
    handlers.status = [&] { return std::string(pipeline->mode() == PipelineMode::track ? "mode track" : "mode detect"); };
    handlers.close = [&] { out.close(); };
    handlers.report = [&](const LoopResult& result) {
      stats.corrupt = result.corrupt_note();
      RunEnd end{describe(dev->info()), "", result.reason(), 0, ""};
      end.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      end.input = (scene ? std::string("the synthetic scene") : std::string(io::to_string(source->kind())) + " " + input) + ", t from " +
                  std::string(io::to_string(source->time_base())) +
                  (source->reconnects() ? ", reconnected " + std::to_string(source->reconnects()) + " times" : std::string()) +
                  (device_reopens ? ", device reopened " + std::to_string(device_reopens) + " times after a fault" : std::string());
      if (pairs) end.stereo = stereo.describe(input);
      stats.print(std::cout, end);
      if (scene)
        std::cout << "run: accuracy on the synthetic scene: the fish among the regions on " << score.found << " of "
                  << score.detection_frames << " detection frames; tracked on " << score.tracked << " frames, mean IoU "
                  << (score.tracked ? score.iou_sum / score.tracked : 0.0) << "\n";
    };
    run_frame_loop(*source, {input.empty() ? std::string("the synthetic scene") : input, frames, !quiet}, handlers);
  }
};

}  // namespace

void add_run_command(CLI::App& app) {
  auto state = std::make_shared<RunCommand>();
  auto* cmd = app.add_subcommand("run", "the main job: enhance, detect, track; with no INPUT, on the built-in synthetic underwater scene");
  cmd->footer(
      "Configuration: the defaults, then --config FILE.yaml (aquavis config --dump prints every key), then the options.\n"
      "Exit codes: 0 done; 1 device or internal failure; 2 bad option, configuration or frame size; 3 input or output\n"
      "missing, unreadable or unwritable (a camera or stream that cannot be opened); 4 no such backend or device;\n"
      "5 device timeout; 6 input lost mid-run (camera or stream dropped, video truncated); 130 Ctrl-C (143 SIGTERM).\n"
      "The JSON lines written before any stop are complete, and the summary is printed in every case.");
  cmd->add_option("INPUT", state->input,
                  "video file, image folder, CDnet (input/) or OTB/VOT (img/) sequence, camera (/dev/videoN or N), or stream URL "
                  "(rtsp://, http://, udp://, ...); default: the synthetic scene");
  cmd->add_option("--config", state->config, "YAML configuration (see `aquavis config --dump`)");
  cmd->add_option("--json", state->outputs.json,
                  "JSON lines, one per frame, flushed as written: frame, t, mode, regions, track, guidance, ms (a stereo source: "
                  "range of each box, altitude)");
  cmd->add_option("--video", state->outputs.video, "annotated output: a video file (.avi, .mp4, ...) or else a folder of PNG frames");
  cmd->add_option("--masks", state->outputs.masks, "folder for the foreground mask of each detection frame (PNG, 255 = foreground)");
  cmd->add_option("-o,--output", state->outputs.enhanced, "folder for the enhanced frames, as the stages saw them");
  cmd->add_option("--frames", state->frames, "stop after this many frames (the synthetic scene: its length)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--scene-size", state->scene_size, "the synthetic scene's frame size, WxH (default 320x240; with no INPUT)");
  cmd->add_option("--fps", state->sequence_fps, "frame rate of an image sequence, for t (0: t = frame index)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--open-timeout", state->open_timeout_s, "network streams: seconds to wait for the connection")
      ->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--read-timeout", state->read_timeout_s, "network streams: seconds to wait for a frame before the stream counts as lost")
      ->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--reconnect", state->reconnect_attempts,
                  "cameras and streams: open a dropped input again up to this many times in a row before it counts as lost; "
                  "a device fault on a frame (exit 1 or 5 without it): reopen the device and restart the pipeline as often")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--reconnect-delay", state->reconnect_delay_s, "seconds between reconnection attempts")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_flag("-q,--quiet", state->quiet, "no progress line");
  const PipelineParams defaults;
  auto& keys = state->pipeline_keys;
  keys.add_switch(*cmd, "--no-enhance", "enhance.enabled", "false");
  keys.add(*cmd, "--detect-every", "detect.every", defaults);
  keys.add(*cmd, "--wake-frames", "wake.frames", defaults);
  keys.add(*cmd, "--wake-area", "wake.area", defaults);
  keys.add(*cmd, "--verify-frames", "track.verify_frames", defaults);
  cmd->add_option("--set", state->sets, "KEY=VALUE: any configuration key (repeatable), e.g. --set guidance.dead_band=0.2");
  state->enhance.add_to(*cmd, defaults);
  state->detect.add_to(*cmd, defaults, "--bg-learning-rate");
  state->track.add_to(*cmd, defaults, "--fct-learning-rate");
  state->stereo.add_to(*cmd);
  state->device.add_to(*cmd);
  cmd->callback([state] { state->run(); });
}

}  // namespace aquavis::cli
