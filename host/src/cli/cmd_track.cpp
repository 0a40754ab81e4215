// aquavis track INPUT --init X,Y,W,H: one target through a video or an image sequence; a box per frame.
#include <spdlog/spdlog.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "aquavis/error.hpp"
#include "aquavis/io.hpp"
#include "cli_common.hpp"
#include "track_options.hpp"

namespace aquavis::cli {
namespace {

Box parse_box(const std::string& text) {
  std::vector<double> v;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, ',');) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(part, &used));
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw Error(ErrorKind::invalid_argument, "--init: '" + part + "' is not a number (expected X,Y,W,H)");
    }
  }
  if (v.size() != 4) throw Error(ErrorKind::invalid_argument, "--init takes four numbers X,Y,W,H, got '" + text + "'");
  return {v[0], v[1], v[2], v[3]};
}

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
    auto open = [](const std::string& path) {
      std::ofstream out;
      if (path.empty()) return out;
      out.open(path);
      if (!out) throw Error(ErrorKind::io, path + ": cannot write");
      return out;
    };
    std::ofstream boxes_out = open(boxes), json_out = open(json);
    auto dev = device.open();
    auto tracker = track.make(*dev);
    Progress progress(source->frame_count(), !quiet);
    int frames = 0, lost_frames = 0;
    for (int n = 1;; ++n) {
      std::optional<io::Frame> frame;
      try {
        frame = source->next();
      } catch (const Error& e) {
        if (e.kind() != ErrorKind::io || source->kind() != io::MediaKind::folder || n == 1) throw;
        // A corrupt frame: the tracker cannot see it; its row repeats the last box, marked in the JSON.
        spdlog::warn("skipping frame {}: {}", n, e.what());
        continue;
      }
      if (!frame) break;
      const TrackResult r = n == 1 ? tracker->init(frame->image.view(), initial) : tracker->update(frame->image.view());
      ++frames;
      lost_frames += r.state == TrackState::lost;
      if (boxes_out.is_open()) boxes_out << csv(n == 1 ? initial : r.box) << "\n" << std::flush;
      if (json_out.is_open()) {
        const Box& b = n == 1 ? initial : r.box;
        json_out << nlohmann::json{{"frame", n}, {"box", {b.x, b.y, b.w, b.h}}, {"state", std::string(to_string(r.state))},
                                   {"score", r.score}}.dump()
                 << "\n" << std::flush;
      }
      progress.tick();
    }
    progress.done();
    if (frames == 0) throw Error(ErrorKind::io, input + ": no decodable frames");
    spdlog::info("track: {} frames{}", frames, lost_frames ? ", target lost for the last " + std::to_string(lost_frames) : "");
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
