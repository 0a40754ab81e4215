// aquavis eval track SEQ_DIR...: OTB-style scores of the tracker (and, without motion prediction, the
// ablation), optionally beside OpenCV's MIL, KCF and CSRT on the same frames in the same run; success and
// precision plots. Frames are decoded before timing, so fps is the tracker's own speed.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <opencv2/tracking.hpp>
#include <opencv2/video/tracking.hpp>

#include "aquavis/error.hpp"
#include "aquavis/io.hpp"
#include "aquavis/otb.hpp"
#include "cli_common.hpp"
#include "track_options.hpp"

namespace aquavis::cli {
namespace {

struct Run {
  std::string tracker;
  otb::Scores scores;
  double fps = 0;
};

std::vector<HostImage> read_frames(const otb::Sequence& seq) {
  auto source = io::open_source(seq.root);
  std::vector<HostImage> frames;
  while (auto f = source->next()) frames.push_back(std::move(f->image));
  if (frames.empty()) throw Error(ErrorKind::io, seq.root.string() + ": no frames");
  return frames;
}

// Times `step(i)` over frames 1..n-1 after `start()` on frame 0; step returns the box or nullopt (lost).
Run run_tracker(const std::string& name, const otb::Sequence& seq, std::size_t n, const std::function<void()>& start,
                const std::function<std::optional<Box>(std::size_t)>& step) {
  std::vector<std::optional<Box>> boxes(n);
  boxes[0] = seq.truth[0];
  start();
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 1; i < n; ++i) boxes[i] = step(i);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {name, otb::score(boxes, seq.truth), seconds > 0 ? double(n - 1) / seconds : 0.0};
}

cv::Mat as_mat(const HostImage& img) {
  return cv::Mat(img.desc.height, img.desc.width, CV_8UC(img.desc.channels), const_cast<std::uint8_t*>(img.bytes.data()));
}

struct EvalTrackCommand {
  std::vector<std::string> roots;
  bool anchors = false;
  std::string plots;
  int frame_step = 1;
  TrackOptions track;
  DeviceOptions device;

  std::vector<Run> evaluate(const otb::Sequence& full, Device& dev) const {
    // --frame-step N: every N-th frame and its truth, as a robot running at 1/N of the frame rate sees it.
    otb::Sequence seq = full;
    std::vector<HostImage> frames;
    {
      std::vector<HostImage> all = read_frames(full);
      seq.truth.clear();
      for (std::size_t i = 0; i < all.size() && i < full.truth.size(); i += std::size_t(frame_step)) {
        frames.push_back(std::move(all[i]));
        seq.truth.push_back(full.truth[i]);
      }
    }
    const std::size_t n = std::min(frames.size(), seq.truth.size());
    if (!seq.truth[0]) throw Error(ErrorKind::io, seq.root.string() + ": the first frame has no ground-truth box to start from");
    std::vector<Run> runs;
    auto ours = [&](const std::string& label, KalmanModel model) {
      auto tracker = track.make(dev, model);
      runs.push_back(run_tracker(label, seq, n, [&] { tracker->init(frames[0].view(), *seq.truth[0]); }, [&](std::size_t i) {
        const TrackResult r = tracker->update(frames[i].view());
        return r.state == TrackState::lost ? std::nullopt : std::optional<Box>(r.box);
      }));
    };
    const KalmanModel model = track.resolved().track.kalman;
    ours(track.label(model), model);
    if (model != KalmanModel::off) ours(track.label(KalmanModel::off) + " (no prediction)", KalmanModel::off);
    if (anchors) {
      const std::vector<std::pair<std::string, std::function<cv::Ptr<cv::Tracker>()>>> opencv{
          {"opencv MIL", [] { return cv::TrackerMIL::create(); }},
          {"opencv KCF", [] { return cv::TrackerKCF::create(); }},
          {"opencv CSRT", [] { return cv::TrackerCSRT::create(); }}};
      for (const auto& [label, make] : opencv) {
        cv::Ptr<cv::Tracker> t = make();
        bool warned = false;
        const Box& b = *seq.truth[0];
        runs.push_back(run_tracker(label, seq, n,
                                   [&] {
                                     t->init(as_mat(frames[0]), cv::Rect(int(std::lround(b.x)), int(std::lround(b.y)),
                                                                         int(std::lround(b.w)), int(std::lround(b.h))));
                                   },
                                   [&](std::size_t i) {
                                     cv::Rect r;
                                     // OpenCV's trackers may throw on a box that drifted off the frame
                                     // (seen with KCF on Dog1): that frame is a failure, like update() = false.
                                     try {
                                       if (!t->update(as_mat(frames[i]), r)) return std::optional<Box>();
                                     } catch (const cv::Exception& e) {
                                       if (!warned) spdlog::warn("{} on {} frame {}: {}", label, seq.name, i + 1, e.what());
                                       warned = true;
                                       return std::optional<Box>();
                                     }
                                     return std::optional<Box>(Box{double(r.x), double(r.y), double(r.width), double(r.height)});
                                   }));
      }
    }
    return runs;
  }

  void run() const {
    track.check();
    std::vector<otb::Sequence> sequences;
    for (const auto& r : roots) sequences.push_back(otb::open_sequence(r));
    auto dev = device.open();
    std::vector<std::vector<Run>> all;
    std::printf("%-12s %-30s %7s %7s %7s %8s %9s\n", "sequence", "tracker", "SR>0.5", "AUC", "P@20", "CLE px", "fps");
    for (const auto& seq : sequences) {
      all.push_back(evaluate(seq, *dev));
      for (const auto& r : all.back())
        std::printf("%-12s %-30s %7.3f %7.3f %7.3f %8.1f %9.1f\n", seq.name.c_str(), r.tracker.c_str(), r.scores.success_rate,
                    r.scores.auc, r.scores.precision20, r.scores.mean_centre_error, r.fps);
      if (!plots.empty()) {
        std::vector<otb::Curve> curves;
        for (const auto& r : all.back()) curves.push_back({r.tracker, r.scores});
        otb::write_plots(std::filesystem::path(plots) / (seq.name + ".png"), seq.name, curves);
      }
    }
    // The mean over sequences, each sequence weighing the same (as the anchors in shared/data were taken).
    std::vector<otb::Curve> mean;
    std::printf("%-12s %-30s %7s %7s %7s %8s %9s\n", "mean", "", "SR>0.5", "AUC", "P@20", "CLE px", "fps (median)");
    for (std::size_t t = 0; t < all[0].size(); ++t) {
      otb::Scores m;
      m.success.assign(21, 0.0);
      m.precision.assign(51, 0.0);
      std::vector<double> fps;
      for (const auto& runs : all) {
        const otb::Scores& s = runs[t].scores;
        m.success_rate += s.success_rate / double(all.size());
        m.auc += s.auc / double(all.size());
        m.precision20 += s.precision20 / double(all.size());
        m.mean_centre_error += s.mean_centre_error / double(all.size());
        for (std::size_t k = 0; k < 21; ++k) m.success[k] += s.success[k] / double(all.size());
        for (std::size_t k = 0; k < 51; ++k) m.precision[k] += s.precision[k] / double(all.size());
        fps.push_back(runs[t].fps);
      }
      std::sort(fps.begin(), fps.end());
      std::printf("%-12s %-30s %7.3f %7.3f %7.3f %8.1f %9.1f\n", "mean", all[0][t].tracker.c_str(), m.success_rate, m.auc,
                  m.precision20, m.mean_centre_error, fps[fps.size() / 2]);
      mean.push_back({all[0][t].tracker, m});
    }
    if (!plots.empty()) {
      otb::write_plots(std::filesystem::path(plots) / "overall.png", fmt::format("{} sequences", sequences.size()), mean);
      spdlog::info("plots written to {}", plots);
    }
  }
};

}  // namespace

void add_eval_track_command(CLI::App& eval) {
  auto state = std::make_shared<EvalTrackCommand>();
  auto* cmd = eval.add_subcommand("track", "OTB success/precision of the tracker on OTB or VOT sequences");
  cmd->add_option("SEQ_DIR", state->roots, "sequence folders: img/ + groundtruth_rect.txt (OTB) or groundtruth.txt (VOT)")->required();
  cmd->add_flag("--anchors", state->anchors, "also run OpenCV's MIL, KCF and CSRT on the same frames");
  cmd->add_option("--plots", state->plots, "folder for success and precision plots (PNG), per sequence and overall");
  cmd->add_option("--frame-step", state->frame_step, "track every N-th frame only (a robot at 1/N of the frame rate)")
      ->check(CLI::Range(1, 30))->capture_default_str();
  state->track.add_to(*cmd);
  state->device.add_to(*cmd);
  cmd->callback([state] { state->run(); });
}

}  // namespace aquavis::cli
