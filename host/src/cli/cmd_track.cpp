// aquavis track INPUT --init X,Y,W,H: one target through a video or an image sequence; a box per frame.
#include <spdlog/spdlog.h>

#include <cmath>
#include <optional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "aquavis/error.hpp"
#include "aquavis/io.hpp"
#include "box_text.hpp"
#include "cli_common.hpp"
#include "frame_loop.hpp"
#include "json_text.hpp"
#include "track_options.hpp"

namespace aquavis::cli {
namespace {

std::string csv(const Box& b) {
  std::ostringstream out;
  out << b.x << "," << b.y << "," << b.w << "," << b.h;
  return out.str();
}

struct TrackCommand {
  std::string input, init, boxes, json;
  bool quiet = false;
  TrackOptions track;
  DeviceOptions device;

  void run() const {
    const Box initial = parse_box(init);
    track.check();  // bad options fail before any file is touched
    auto source = io::open_source(input);
    LineFile boxes_out = boxes.empty() ? LineFile() : LineFile(boxes), json_out = json.empty() ? LineFile() : LineFile(json);
    auto dev = device.open();
    auto tracker = track.make(*dev);
    spdlog::info("tracker: {}", tracker->describe());
    int lost_frames = 0;
    std::optional<TrackResult> last;  // the last frame's result, with the box written for it
    auto write = [&](int n, const TrackResult& r, bool corrupt) {
      if (boxes_out.is_open()) boxes_out.write(csv(r.box));
      if (json_out.is_open()) {
        nlohmann::json line{{"frame", n}, {"box", {r.box.x, r.box.y, r.box.w, r.box.h}}, {"state", std::string(to_string(r.state))},
                            {"score", r.score}};
        if (corrupt) line["corrupt"] = true;
        json_out.write(json_text(line));
      }
    };
    FrameHandlers handlers;
    handlers.on_frame = [&](const FrameSlot& slot) {
      if (!slot.frame) {
        // A corrupt frame: the tracker cannot see it; its row repeats the last box (so every later row
        // stays on its frame), marked in the JSON. The first frame is the one --init is a box on.
        if (!last) throw Error(ErrorKind::io, input + ": the first frame cannot be decoded, and --init is its box");
        write(slot.number, *last, true);
        return;
      }
      const bool first = !last;
      const TrackResult r = first ? tracker->init(slot.frame->image.view(), initial) : tracker->update(slot.frame->image.view());
      // The first row is the initial box as the tracker took it: clipped to the frame (docs/cli.md).
      lost_frames += r.state == TrackState::lost;
      write(slot.number, r, false);
      last = r;
    };
    handlers.close = [&] {
      boxes_out.close();
      json_out.close();
    };
    handlers.report = [&](const LoopResult& result) {
      const std::string corrupt = result.corrupt_note();
      spdlog::info("track: {} frames{}{}{}", result.frames, lost_frames ? ", target lost for the last " + std::to_string(lost_frames) : "",
                   corrupt.empty() ? "" : ", " + corrupt + ": their rows repeat the last box",
                   result.end == LoopEnd::end_of_input ? "" : "; ended: " + result.reason());
    };
    run_frame_loop(*source, {input, 0, !quiet}, handlers);
  }
};

}  // namespace

void add_track_command(CLI::App& app) {
  auto state = std::make_shared<TrackCommand>();
  auto* cmd = app.add_subcommand("track", "follow one target from an initial box (fast compressive tracker + Kalman)");
  cmd->add_option("INPUT", state->input, "video, image folder, OTB/VOT sequence (img/)")->required();
  cmd->add_option("--init", state->init, "initial box X,Y,W,H (decimals allowed; the output uses the same convention)")->required();
  cmd->add_option("--boxes", state->boxes, "one x,y,w,h row per frame, the first being the initial box");
  cmd->add_option("--json", state->json, "JSON lines: frame, box, state (tracking/predicted/lost), score");
  cmd->add_flag("-q,--quiet", state->quiet, "no progress line");
  state->track.add_to(*cmd);
  state->device.add_to(*cmd);
  cmd->callback([state] { state->run(); });
}

}  // namespace aquavis::cli
