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
  std::vector<double> seed_aucs;  // aquavis's trackers: the AUC of each --seeds run, in seed order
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
  return {name, otb::score(boxes, seq.truth), seconds > 0 ? double(n - 1) / seconds : 0.0, {}};
}

// The mean of several runs' scores, each weighing the same (success and precision curves point by point),
// with the frames they scored between them; their median fps.
Run mean_of(const std::vector<Run>& runs) {
  Run m{runs.at(0).tracker, {}, 0, {}};
  m.scores.success.assign(21, 0.0);
  m.scores.precision.assign(51, 0.0);
  const double share = 1.0 / double(runs.size());
  std::vector<double> fps;
  for (const Run& r : runs) {
    const otb::Scores& s = r.scores;
    m.scores.frames += s.frames;
    m.scores.success_rate += s.success_rate * share;
    m.scores.auc += s.auc * share;
    m.scores.precision20 += s.precision20 * share;
    m.scores.mean_centre_error += s.mean_centre_error * share;
    for (std::size_t k = 0; k < 21; ++k) m.scores.success[k] += s.success[k] * share;
    for (std::size_t k = 0; k < 51; ++k) m.scores.precision[k] += s.precision[k] * share;
    fps.push_back(r.fps);
  }
  std::sort(fps.begin(), fps.end());
  m.fps = fps[fps.size() / 2];
  return m;
}

cv::Mat as_mat(const HostImage& img) {
  return cv::Mat(img.desc.height, img.desc.width, CV_8UC(img.desc.channels), const_cast<std::uint8_t*>(img.bytes.data()));
}

struct EvalTrackCommand {
  std::vector<std::string> roots;
  bool anchors = false;
  std::string plots;
  int frame_step = 1;
  int seeds = 1;
  TrackOptions track;
  DeviceOptions device;

  std::uint32_t first_seed() const { return track.resolved().track.seed; }

  // The ablation, seed by seed: each seed's mean AUC over the sequences, with prediction (all[s][0])
  // and without (all[s][1]); one FCT run moves by about 0.1 from seed to seed on 12 synthetic sequences,
  // so the two are compared per seed, on the same random features.
  void print_ablation(const std::vector<std::vector<Run>>& all) const {
    const std::size_t n = all[0][0].seed_aucs.size();
    std::vector<double> with(n, 0.0), without(n, 0.0);
    for (const auto& runs : all)
      for (std::size_t k = 0; k < n; ++k) {
        with[k] += runs[0].seed_aucs[k] / double(all.size());
        without[k] += runs[1].seed_aucs[k] / double(all.size());
      }
    int higher = 0, lower = 0;
    double lowest = 1e9, highest = -1e9, sum = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const double d = with[k] - without[k];
      higher += d > 1e-9 ? 1 : 0;
      lower += d < -1e-9 ? 1 : 0;
      lowest = std::min(lowest, d);
      highest = std::max(highest, d);
      sum += d;
    }
    const std::string over = n == 1 ? fmt::format("seed {}", first_seed())
                                    : fmt::format("seeds {}..{}", first_seed(), first_seed() + std::uint32_t(n - 1));
    std::printf("ablation over %s: %s minus no prediction, mean AUC %+.3f (%+.3f to %+.3f); higher on %d, equal on %d, lower on %d\n",
                over.c_str(), all[0][0].tracker.c_str(), sum / double(n), lowest, highest, higher, int(n) - higher - lower, lower);
  }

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
    // --seeds N: FCT's features and negatives are random; one run per seed, scored as their mean.
    auto ours = [&](const std::string& label, KalmanModel model) {
      std::vector<Run> per_seed;
      for (int k = 0; k < seeds; ++k) {
        auto tracker = track.make(dev, model, first_seed() + std::uint32_t(k));
        per_seed.push_back(run_tracker(label, seq, n, [&] { tracker->init(frames[0].view(), *seq.truth[0]); }, [&](std::size_t i) {
          const TrackResult r = tracker->update(frames[i].view());
          return r.state == TrackState::lost ? std::nullopt : std::optional<Box>(r.box);
        }));
      }
      runs.push_back(mean_of(per_seed));
      for (const Run& r : per_seed) runs.back().seed_aucs.push_back(r.scores.auc);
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
    if (seeds > 1 && track.resolved().tracker != TrackerKind::fct)
      throw Error(ErrorKind::invalid_argument, "--seeds: only the fct tracker draws random features; siam gives the same boxes every run");
    std::vector<otb::Sequence> sequences;
    for (const auto& r : roots) sequences.push_back(otb::open_sequence(r));
    auto dev = device.open();
    std::vector<std::vector<Run>> all;
    if (seeds > 1) std::printf("aquavis rows: the mean of %d runs, seeds %u..%u\n", seeds, first_seed(), first_seed() + std::uint32_t(seeds - 1));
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
      std::vector<Run> of_tracker;
      for (const auto& runs : all) of_tracker.push_back(runs[t]);
      const Run m = mean_of(of_tracker);
      std::printf("%-12s %-30s %7.3f %7.3f %7.3f %8.1f %9.1f\n", "mean", m.tracker.c_str(), m.scores.success_rate, m.scores.auc,
                  m.scores.precision20, m.scores.mean_centre_error, m.fps);
      mean.push_back({m.tracker, m.scores});
    }
    if (all[0].size() > 1 && !all[0][1].seed_aucs.empty()) print_ablation(all);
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
  cmd->add_option("--seeds", state->seeds, "FCT: score the mean of N runs, seeds --seed .. --seed + N - 1 (its features are random)")
      ->check(CLI::Range(1, 1000))->capture_default_str();
  state->track.add_to(*cmd);
  state->device.add_to(*cmd);
  cmd->callback([state] { state->run(); });
}

}  // namespace aquavis::cli
