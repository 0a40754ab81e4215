// aquavis detect INPUT: moving-target detection on a video or an image sequence; masks and boxes out.
#include <spdlog/spdlog.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "aquavis/detector.hpp"
#include "aquavis/error.hpp"
#include "aquavis/io.hpp"
#include "cli_common.hpp"
#include "detect_options.hpp"
#include "frame_loop.hpp"
#include "stop_signals.hpp"
#include "json_text.hpp"

namespace aquavis::cli {
namespace {

nlohmann::json region_json(const reference::Region& r) {
  return {{"box", {r.box.x, r.box.y, r.box.w, r.box.h}}, {"area", r.area}, {"centroid", {r.cx, r.cy}}};
}

struct DetectCommand {
  std::string input, masks, boxes;
  bool quiet = false;
  DetectOptions detect;
  DeviceOptions device;

  void run() const {
    const DetectorParams params = detect.resolved();
    auto source = io::open_source(input);
    LineFile boxes_out = boxes.empty() ? LineFile() : LineFile(boxes);
    if (!masks.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(masks, ec);
      if (ec) throw Error(ErrorKind::io, masks + ": cannot create the mask folder: " + ec.message());
    }
    auto mask_sink = masks.empty() ? nullptr : io::open_sink(masks, io::MediaKind::folder, 0);
    auto dev = device.open();
    Detector detector(*dev, params);
    detect.apply_roi(detector);
    int global_changes = 0;
    FrameHandlers handlers;
    // A corrupt frame gets no mask and no line; the lines' frame numbers keep the slot.
    handlers.on_frame = [&](const FrameSlot& slot) {
      if (!slot.frame) return;
      const io::Frame& frame = *slot.frame;
      const int n = slot.number;
      const Detection d = detector.detect(frame.image.view());
      global_changes += d.global_change;
      if (mask_sink) {
        // in000123.jpg -> in000123.png; video frames -> frame000123.png (1-based)
        std::string name = source->kind() == io::MediaKind::video ? "frame" + std::string(6 - std::min<std::size_t>(6, std::to_string(n).size()), '0') + std::to_string(n)
                                                                  : std::filesystem::path(frame.name).stem().string();
        const io::Frame mask{d.scale == 1 ? d.mask : full_frame_mask(d, frame.image.desc), name + ".png", n};
        const HoldStopSignals whole_file;  // a second Ctrl-C lands once the mask is renamed into place
        mask_sink->write(mask);
      }
      if (boxes_out.is_open()) {
        nlohmann::json line{{"frame", n},
                            {"regions", nlohmann::json::array()},
                            {"target", nullptr},
                            {"foreground", d.foreground_fraction},
                            {"global_change", d.global_change}};
        for (const auto& r : d.regions) line["regions"].push_back(region_json(r));
        if (d.target) line["target"] = region_json(*d.target);
        boxes_out.write(json_text(line));
      }
    };
    handlers.close = [&] {
      if (mask_sink) mask_sink->close();
      boxes_out.close();
    };
    handlers.report = [&](const LoopResult& result) {
      const std::string corrupt = result.corrupt_note();
      spdlog::info("detect: {} frames{}{}{}", result.frames, corrupt.empty() ? "" : ", " + corrupt,
                   global_changes ? ", " + std::to_string(global_changes) + " global changes (model re-learnt)" : "",
                   result.end == LoopEnd::end_of_input ? "" : "; ended: " + result.reason());
    };
    run_frame_loop(*source, {input, 0, !quiet}, handlers);
  }
};

}  // namespace

void add_detect_command(CLI::App& app) {
  auto state = std::make_shared<DetectCommand>();
  auto* cmd = app.add_subcommand("detect", "moving-target detection (background model, morphology, connected regions)");
  cmd->add_option("INPUT", state->input, "video, image folder, CDnet sequence (input/) or OTB/VOT sequence (img/)")->required();
  cmd->add_option("--masks", state->masks, "folder for one 8-bit PNG mask per frame (255 = foreground)");
  cmd->add_option("--boxes", state->boxes, "JSON lines: frame, regions (box, area, centroid), target, foreground share, global_change");
  cmd->add_flag("-q,--quiet", state->quiet, "no progress line");
  state->detect.add_to(*cmd, DetectOptions::standalone_defaults());
  state->device.add_to(*cmd);
  cmd->callback([state] { state->run(); });
}

}  // namespace aquavis::cli
