// aquavis eval track SEQ_DIR...: OTB-style scores of the tracker (and, without motion prediction, the
// ablation), optionally beside OpenCV's MIL, KCF and CSRT on the same frames in the same run; success and
// precision plots. --protocol vot drives every tracker by VOT's reset-based protocol instead (aquavis/vot.hpp:
// accuracy, failures, robustness, EAO). Frames are decoded before timing, so fps is the tracker's own speed. Sequences of the
// fixed tuning / validation split (aquavis/tracking_split.hpp) are summarised per set, with the spread of
// the per-sequence AUCs, so that a default chosen on one set is seen on the other.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/tracking.hpp>
#include <opencv2/video/tracking.hpp>

#include "aquavis/error.hpp"
#include "aquavis/io.hpp"
#include "aquavis/otb.hpp"
#include "aquavis/pipeline.hpp"
#include "aquavis/tracking_split.hpp"
#include "aquavis/vot.hpp"
#include "cli_common.hpp"
#include "stop_signals.hpp"
#include "json_text.hpp"
#include "track_options.hpp"

namespace aquavis::cli {
namespace {

// VOT accuracy, or "-" when no frame was left after the burn-ins (a tracker that fails within 10 frames
// of every re-initialisation).
std::string accuracy_text(double accuracy) { return std::isnan(accuracy) ? "-" : fmt::format("{:.3f}", accuracy); }

struct Run {
  std::string tracker;
  otb::Scores scores;
  double fps = 0;
  std::vector<double> seed_aucs;  // aquavis's trackers: the AUC of each --seeds run, in seed order
  std::vector<vot::Frame> vot;    // --protocol vot: the run's frames (scores: vot::score)
};

enum class Protocol { otb, vot };

// A tracker as the protocols drive it: (re)started on frame i with a box, then a box per frame, or
// nullopt when it reports the target lost.
struct Driven {
  std::function<void(std::size_t, const Box&)> init;
  std::function<std::optional<Box>(std::size_t)> update;
};

std::vector<HostImage> read_frames(const otb::Sequence& seq, const StopSignals& stop) {
  auto source = io::open_source(seq.root);
  std::vector<HostImage> frames;
  while (auto f = source->next()) {
    frames.push_back(std::move(f->image));
    stop.throw_if_received();
  }
  if (frames.empty()) throw Error(ErrorKind::io, seq.root.string() + ": no frames");
  return frames;
}

// The frames and the ground-truth rows of a sequence should be as many. When they are not, only the
// shorter of the two is scored, and the report says which frames that was.
std::string coverage_warning(const otb::Sequence& seq, std::size_t frames) {
  const std::size_t rows = seq.truth.size();
  if (rows == frames) return {};
  if (rows < frames)
    return fmt::format("{}: {} frames but {} ground-truth rows: only frames 1..{} are tracked and scored", seq.name, frames, rows, rows);
  return fmt::format("{}: {} ground-truth rows but {} frames: frames 1..{} are scored, rows {}..{} have no frame and are ignored", seq.name,
                     rows, frames, frames, frames + 1, rows);
}

// OTB: one pass, started on frame 0, timed over frames 1..n-1. VOT: the reset-based protocol over frames
// 0..n-1, timed whole (re-initialisations included).
Run run_tracker(const std::string& name, const otb::Sequence& seq, std::size_t n, const Driven& tracker, Protocol protocol) {
  Run run{name, {}, 0, {}, {}};
  if (protocol == Protocol::vot) {
    const std::vector<std::optional<Box>> truth(seq.truth.begin(), seq.truth.begin() + std::ptrdiff_t(n));
    const auto t0 = std::chrono::steady_clock::now();
    run.vot = vot::run(truth, tracker.init, tracker.update);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    run.fps = seconds > 0 ? double(n) / seconds : 0.0;
    return run;
  }
  std::vector<std::optional<Box>> boxes(n);
  boxes[0] = seq.truth[0];
  tracker.init(0, *seq.truth[0]);
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 1; i < n; ++i) boxes[i] = tracker.update(i);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.scores = otb::score(boxes, seq.truth);
  run.fps = seconds > 0 ? double(n - 1) / seconds : 0.0;
  return run;
}

// The mean of several runs' scores, each weighing the same (success and precision curves point by point),
// with the frames they scored between them; their median fps.
Run mean_of(const std::vector<Run>& runs) {
  Run m{runs.at(0).tracker, {}, 0, {}, {}};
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

// The runs of one set of sequences, summarised: each sequence weighs the same.
struct SetSummary {
  std::string set;                     // tuning, validation, other (outside the split) or all
  std::vector<std::string> sequences;
  std::vector<Run> mean;               // per tracker, in the runs' order
  std::vector<otb::Spread> auc;        // per tracker: the spread of the per-sequence AUCs
  std::string ablation;                // "" without an ablation
  std::vector<vot::Scores> vot;        // --protocol vot: per tracker, over the set's sequences
};

struct EvalTrackCommand {
  std::vector<std::string> roots;
  bool anchors = false;
  std::string plots, split = "all", json, markdown, protocol_name = "otb";
  std::vector<std::string> models, sets;
  int frame_step = 1;
  int seeds = 1;
  TrackOptions track;
  DeviceOptions device;

  // The tracker options, then --set.
  PipelineParams params() const {
    PipelineParams p = track.resolved();
    apply_set_options(sets, p);
    validate(p.track);
    return p;
  }
  std::uint32_t first_seed() const { return params().track.seed; }
  Protocol protocol() const { return protocol_name == "vot" ? Protocol::vot : Protocol::otb; }

  // The nano tracker has no motion model (--kalman does nothing there): one run, no ablation.
  bool has_motion_model() const { return params().tracker != TrackerKind::nano; }

  // --models, or --kalman and (unless it is off) no prediction, the ablation; without a motion model, off alone.
  std::vector<KalmanModel> kalman_models() const {
    std::vector<KalmanModel> out;
    for (const auto& name : models) {
      PipelineParams p;
      set_config_value(p, "track.kalman.model", name, "--models " + name);
      out.push_back(p.track.kalman);
    }
    if (!has_motion_model()) return {KalmanModel::off};
    if (!out.empty()) return out;
    const KalmanModel model = params().track.kalman;
    out.push_back(model);
    if (model != KalmanModel::off) out.push_back(KalmanModel::off);
    return out;
  }

  std::string label(KalmanModel model) const {
    PipelineParams p = params();
    p.track.kalman = model;
    std::string name = "aquavis " + config_value(p, "track.tracker");
    if (!has_motion_model()) return name;
    if (model == KalmanModel::off) return name + (models.empty() ? " (no prediction)" : "");
    name += "+kalman(" + config_value(p, "track.kalman.model");
    if (p.tracker == TrackerKind::fct && p.track.innovation_gate > 0) name += fmt::format(", gate {:g}", p.track.innovation_gate);
    return name + ")";
  }

  // The ablation, seed by seed: each seed's mean AUC over the sequences, with the first model
  // (all[s][0]) and without prediction (all[s][off]); one FCT run moves by about 0.1 from seed to seed on
  // 12 synthetic sequences, so the two are compared per seed, on the same random features.
  std::string ablation(const std::vector<const std::vector<Run>*>& all, std::size_t off) const {
    const std::size_t n = (*all[0])[0].seed_aucs.size();
    std::vector<double> with(n, 0.0), without(n, 0.0);
    for (const auto* runs : all)
      for (std::size_t k = 0; k < n; ++k) {
        with[k] += (*runs)[0].seed_aucs[k] / double(all.size());
        without[k] += (*runs)[off].seed_aucs[k] / double(all.size());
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
    return fmt::format("ablation over {}: {} minus no prediction, mean AUC {:+.3f} ({:+.3f} to {:+.3f}); higher on {}, equal on {}, lower on {}",
                       over, (*all[0])[0].tracker, sum / double(n), lowest, highest, higher, int(n) - higher - lower, lower);
  }

  // The runs on one sequence; `coverage` gets the warning when its frames and ground-truth rows differ
  // in number. Throws Interrupted when a stop signal came.
  std::vector<Run> evaluate(const otb::Sequence& full, Device& dev, const StopSignals& stop, std::string& coverage) const {
    // --frame-step N: every N-th frame and its truth, as a robot running at 1/N of the frame rate sees it.
    otb::Sequence seq = full;
    std::vector<HostImage> frames;
    {
      std::vector<HostImage> all = read_frames(full, stop);
      coverage = coverage_warning(full, all.size());
      if (!coverage.empty()) spdlog::warn("{}", coverage);
      seq.truth.clear();
      for (std::size_t i = 0; i < all.size() && i < full.truth.size(); i += std::size_t(frame_step)) {
        frames.push_back(std::move(all[i]));
        seq.truth.push_back(full.truth[i]);
      }
    }
    const std::size_t n = std::min(frames.size(), seq.truth.size());
    if (!seq.truth[0]) throw Error(ErrorKind::io, seq.root.string() + ": the first frame has no ground-truth box to start from");
    std::vector<Run> runs;
    const PipelineParams base = params();
    // --seeds N: FCT's features and negatives are random; one run per seed, scored as their mean.
    auto ours = [&](const std::string& name, KalmanModel model) {
      std::vector<Run> per_seed;
      for (int k = 0; k < seeds; ++k) {
        PipelineParams p = base;
        p.track.kalman = model;
        p.track.seed = base.track.seed + std::uint32_t(k);
        auto tracker = make_tracker(dev, p);
        const Driven driven{[&](std::size_t i, const Box& b) { tracker->init(frames[i].view(), b); }, [&](std::size_t i) {
                              stop.throw_if_received();
                              const TrackResult r = tracker->update(frames[i].view());
                              return r.state == TrackState::lost ? std::nullopt : std::optional<Box>(r.box);
                            }};
        per_seed.push_back(run_tracker(name, seq, n, driven, protocol()));
      }
      if (protocol() == Protocol::vot) {  // one seed (run() checks)
        runs.push_back(per_seed[0]);
        return;
      }
      runs.push_back(mean_of(per_seed));
      for (const Run& r : per_seed) runs.back().seed_aucs.push_back(r.scores.auc);
    };
    for (const KalmanModel model : kalman_models()) ours(label(model), model);
    if (anchors) {
      const std::vector<std::pair<std::string, std::function<cv::Ptr<cv::Tracker>()>>> opencv{
          {"opencv MIL", [] { return cv::TrackerMIL::create(); }},
          {"opencv KCF", [] { return cv::TrackerKCF::create(); }},
          {"opencv CSRT", [] { return cv::TrackerCSRT::create(); }}};
      for (const auto& [name, make] : opencv) {
        cv::Ptr<cv::Tracker> t;
        bool warned = false;
        // A fresh tracker at every (re-)initialisation: OpenCV's keep state from their last init.
        const auto start = [&, make = make](std::size_t i, const Box& b) {
          t = make();
          t->init(as_mat(frames[i]),
                  cv::Rect(int(std::lround(b.x)), int(std::lround(b.y)), int(std::lround(b.w)), int(std::lround(b.h))));
        };
        runs.push_back(run_tracker(name, seq, n,
                                   {start,
                                   [&](std::size_t i) {
                                     stop.throw_if_received();
                                     cv::Rect r;
                                     // OpenCV's trackers may throw on a box that drifted off the frame
                                     // (seen with KCF on Dog1): that frame is a failure, like update() = false.
                                     try {
                                       if (!t->update(as_mat(frames[i]), r)) return std::optional<Box>();
                                     } catch (const cv::Exception& e) {
                                       if (!warned) spdlog::warn("{} on {} frame {}: {}", name, seq.name, i + 1, e.what());
                                       warned = true;
                                       return std::optional<Box>();
                                     }
                                     return std::optional<Box>(Box{double(r.x), double(r.y), double(r.width), double(r.height)});
                                   }},
                                   protocol()));
      }
    }
    return runs;
  }

  static std::string set_of(const otb::Sequence& seq) {
    const auto s = otb::split_of(seq.name);
    return s ? otb::to_string(*s) : "other";
  }

  // The sequences of `set` ("all": every one), their mean per tracker, the spread of their AUCs and the ablation.
  SetSummary summarise(const std::string& set, const std::vector<otb::Sequence>& sequences, const std::vector<std::vector<Run>>& all) const {
    SetSummary out{set, {}, {}, {}, {}, {}};
    std::vector<const std::vector<Run>*> of_set;
    for (std::size_t s = 0; s < sequences.size(); ++s)
      if (set == "all" || set_of(sequences[s]) == set) {
        out.sequences.push_back(sequences[s].name);
        of_set.push_back(&all[s]);
      }
    for (std::size_t t = 0; t < all[0].size(); ++t) {
      std::vector<Run> of_tracker;
      std::vector<double> aucs;
      for (const auto* runs : of_set) {
        of_tracker.push_back((*runs)[t]);
        aucs.push_back((*runs)[t].scores.auc);
      }
      if (protocol() == Protocol::vot) {
        std::vector<std::vector<vot::Frame>> frames;
        std::vector<double> fps;
        for (const Run& r : of_tracker) {
          frames.push_back(r.vot);
          fps.push_back(r.fps);
        }
        std::sort(fps.begin(), fps.end());
        out.mean.push_back({of_tracker[0].tracker, {}, fps[fps.size() / 2], {}, {}});
        out.vot.push_back(vot::score(frames));
        continue;
      }
      out.mean.push_back(mean_of(of_tracker));
      out.auc.push_back(otb::spread(aucs));
    }
    if (protocol() == Protocol::vot) return out;
    const auto ms = kalman_models();
    const auto off = std::find(ms.begin(), ms.end(), KalmanModel::off);
    if (ms.size() > 1 && ms[0] != KalmanModel::off && off != ms.end() && !all[0][0].seed_aucs.empty())
      out.ablation = ablation(of_set, std::size_t(off - ms.begin()));
    return out;
  }

  static nlohmann::json vot_json(const vot::Scores& v) {
    auto number = [](double x) { return std::isnan(x) ? nlohmann::json(nullptr) : nlohmann::json(x); };  // NaN: none
    return {{"accuracy", number(v.accuracy)}, {"accuracy_frames", v.accuracy_frames}, {"failures", v.failures},
            {"robustness", v.robustness}, {"frames", v.frames}, {"eao", number(v.eao)}};
  }

  static nlohmann::json scores_json(const Run& r) {
    if (!r.vot.empty()) return {{"tracker", r.tracker}, {"fps", r.fps}, {"vot", vot_json(vot::score(r.vot))}};
    return {{"tracker", r.tracker}, {"frames", r.scores.frames}, {"success_rate", r.scores.success_rate}, {"auc", r.scores.auc},
            {"precision20", r.scores.precision20}, {"mean_centre_error", r.scores.mean_centre_error}, {"fps", r.fps},
            {"seed_aucs", r.seed_aucs}};
  }

  nlohmann::json to_json(const std::vector<otb::Sequence>& sequences, const std::vector<std::vector<Run>>& all,
                         const std::vector<SetSummary>& summaries, const std::vector<std::string>& coverage) const {
    nlohmann::json j{{"seeds", seeds}, {"first_seed", first_seed()}, {"frame_step", frame_step}, {"split", split},
                     {"protocol", protocol_name}, {"sequences", nlohmann::json::array()}, {"sets", nlohmann::json::array()}};
    for (std::size_t s = 0; s < sequences.size(); ++s) {
      nlohmann::json runs = nlohmann::json::array();
      for (const Run& r : all[s]) runs.push_back(scores_json(r));
      j["sequences"].push_back({{"name", sequences[s].name}, {"set", set_of(sequences[s])}, {"runs", runs}});
      if (!coverage[s].empty()) j["sequences"].back()["warning"] = coverage[s];
    }
    for (const SetSummary& m : summaries) {
      nlohmann::json trackers = nlohmann::json::array();
      for (std::size_t t = 0; t < m.mean.size(); ++t) {
        if (!m.vot.empty()) {
          trackers.push_back({{"tracker", m.mean[t].tracker}, {"fps_median", m.mean[t].fps}, {"vot", vot_json(m.vot[t])}});
          continue;
        }
        nlohmann::json row = scores_json(m.mean[t]);
        row.erase("seed_aucs");
        row["fps_median"] = row["fps"];
        row.erase("fps");
        row["auc_spread"] = {{"min", m.auc[t].min}, {"max", m.auc[t].max}, {"stddev", m.auc[t].stddev}};
        trackers.push_back(row);
      }
      nlohmann::json set{{"set", m.set}, {"sequences", m.sequences}, {"trackers", trackers}};
      if (!m.ablation.empty()) set["ablation"] = m.ablation;
      j["sets"].push_back(set);
    }
    return j;
  }

  std::string to_markdown(const std::vector<otb::Sequence>& sequences, const std::vector<std::vector<Run>>& all,
                          const std::vector<SetSummary>& summaries, const std::vector<std::string>& coverage) const {
    std::string md = seeds > 1 ? fmt::format("aquavis rows: the mean of {} runs, seeds {}..{}.\n\n", seeds, first_seed(),
                                             first_seed() + std::uint32_t(seeds - 1))
                               : std::string();
    for (const std::string& warning : coverage)
      if (!warning.empty()) md += "**Warning:** " + warning + ".\n\n";
    if (protocol() == Protocol::vot) return md + vot_markdown(sequences, all, summaries);
    for (const SetSummary& m : summaries) {
      md += fmt::format("### {} ({} sequences: {})\n\n", m.set, m.sequences.size(), fmt::join(m.sequences, ", "));
      md += "| tracker | mean AUC | AUC min | AUC max | AUC sd | SR > 0.5 | P @ 20 px | CLE px | fps (median) |\n";
      md += "|---|--:|--:|--:|--:|--:|--:|--:|--:|\n";
      for (std::size_t t = 0; t < m.mean.size(); ++t) {
        const Run& r = m.mean[t];
        md += fmt::format("| {} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {:.1f} | {:.1f} |\n", r.tracker, r.scores.auc,
                          m.auc[t].min, m.auc[t].max, m.auc[t].stddev, r.scores.success_rate, r.scores.precision20,
                          r.scores.mean_centre_error, r.fps);
      }
      if (!m.ablation.empty()) md += "\n" + m.ablation + "\n";
      md += "\n";
    }
    md += "### AUC per sequence\n\n| sequence | set |";
    for (const Run& r : all[0]) md += " " + r.tracker + " |";
    md += "\n|---|---|";
    for (std::size_t t = 0; t < all[0].size(); ++t) md += "--:|";
    md += "\n";
    for (std::size_t s = 0; s < sequences.size(); ++s) {
      md += "| " + sequences[s].name + " | " + set_of(sequences[s]) + " |";
      for (const Run& r : all[s]) md += fmt::format(" {:.3f} |", r.scores.auc);
      md += "\n";
    }
    return md;
  }

  static std::string vot_markdown(const std::vector<otb::Sequence>& sequences, const std::vector<std::vector<Run>>& all,
                                  const std::vector<SetSummary>& summaries) {
    std::string md = fmt::format("VOT reset-based protocol: re-initialised {} frames after a failure, {}-frame burn-in, EAO over "
                                 "lengths {}..{}; R = failures per 100 frames.\n\n",
                                 vot::kSkipFrames, vot::kBurnIn, vot::kEaoLow, vot::kEaoHigh);
    for (const SetSummary& m : summaries) {
      md += fmt::format("### {} ({} sequences: {})\n\n", m.set, m.sequences.size(), fmt::join(m.sequences, ", "));
      md += "| tracker | accuracy | failures | R | EAO | fps (median) |\n|---|--:|--:|--:|--:|--:|\n";
      for (std::size_t t = 0; t < m.mean.size(); ++t)
        md += fmt::format("| {} | {} | {} | {:.2f} | {:.3f} | {:.1f} |\n", m.mean[t].tracker, accuracy_text(m.vot[t].accuracy), m.vot[t].failures,
                          m.vot[t].robustness, m.vot[t].eao, m.mean[t].fps);
      md += "\n";
    }
    md += "### Accuracy (failures) per sequence\n\n| sequence | set |";
    for (const Run& r : all[0]) md += " " + r.tracker + " |";
    md += "\n|---|---|";
    for (std::size_t t = 0; t < all[0].size(); ++t) md += "--:|";
    md += "\n";
    for (std::size_t s = 0; s < sequences.size(); ++s) {
      md += "| " + sequences[s].name + " | " + set_of(sequences[s]) + " |";
      for (const Run& r : all[s]) {
        const vot::Scores v = vot::score(r.vot);
        md += fmt::format(" {} ({}) |", accuracy_text(v.accuracy), v.failures);
      }
      md += "\n";
    }
    return md;
  }

  void run() const {
    const PipelineParams p = params();
    if (seeds > 1 && p.tracker != TrackerKind::fct)
      throw Error(ErrorKind::invalid_argument, "--seeds: only the fct tracker draws random features; siam gives the same boxes every run");
    if (protocol_name != "otb" && protocol_name != "vot")
      throw Error(ErrorKind::invalid_argument, "--protocol: '" + protocol_name + "' is not otb or vot");
    if (protocol() == Protocol::vot && (seeds > 1 || !plots.empty()))
      throw Error(ErrorKind::invalid_argument, "--protocol vot: scores one run per tracker, with no OTB plots (--seeds and --plots are OTB's)");
    const auto chosen = otb::parse_split(split);
    if (!chosen) throw Error(ErrorKind::invalid_argument, "--split: '" + split + "' is not all, tuning or validation");
    (void)kalman_models();  // a bad --models name fails before any frame is read
    check_output_folder(json, "--json");
    check_output_folder(markdown, "--markdown");
    std::vector<otb::Sequence> sequences;
    for (const auto& r : roots) {
      otb::Sequence seq = otb::open_sequence(r);
      if (*chosen != otb::Split::all && otb::split_of(seq.name) != chosen) {
        spdlog::info("--split {}: {} is not in it, skipped", split, seq.name);
        continue;
      }
      sequences.push_back(std::move(seq));
    }
    if (sequences.empty())
      throw Error(ErrorKind::invalid_argument, fmt::format("--split {}: none of the sequences is in it (it holds {})", split,
                                                           fmt::join(otb::split_sequences(*chosen), ", ")));
    auto dev = device.open();
    const StopSignals stop;  // Ctrl-C: the sequences finished so far are summarised, no report file written
    int interrupted = 0;
    std::vector<std::vector<Run>> all;
    std::vector<std::string> coverage;  // per sequence: the frames/rows warning, or ""
    if (!has_motion_model())
      std::printf("aquavis %s has no motion model: one run, no \"(no prediction)\" ablation row (--kalman and --models do not apply)\n",
                  config_value(p, "track.tracker").c_str());
    if (seeds > 1) std::printf("aquavis rows: the mean of %d runs, seeds %u..%u\n", seeds, first_seed(), first_seed() + std::uint32_t(seeds - 1));
    const bool by_vot = protocol() == Protocol::vot;
    if (by_vot)
      std::printf("VOT reset-based protocol: re-initialised %d frames after a failure, %d-frame burn-in, EAO over lengths %d..%d\n",
                  vot::kSkipFrames, vot::kBurnIn, vot::kEaoLow, vot::kEaoHigh);
    if (by_vot)
      std::printf("%-13s %-11s %-36s %7s %8s %7s %9s\n", "sequence", "set", "tracker", "A", "failures", "R", "fps");
    else
      std::printf("%-13s %-11s %-36s %7s %7s %7s %8s %9s\n", "sequence", "set", "tracker", "SR>0.5", "AUC", "P@20", "CLE px", "fps");
    for (const auto& seq : sequences) {
      try {
        coverage.emplace_back();
        all.push_back(evaluate(seq, *dev, stop, coverage.back()));
      } catch (const Interrupted& e) {
        interrupted = e.signal;
        coverage.pop_back();
        break;
      }
      for (const auto& r : all.back()) {
        if (by_vot) {
          const vot::Scores v = vot::score(r.vot);
          std::printf("%-13s %-11s %-36s %7s %8d %7.2f %9.1f\n", seq.name.c_str(), set_of(seq).c_str(), r.tracker.c_str(), accuracy_text(v.accuracy).c_str(),
                      v.failures, v.robustness, r.fps);
        } else {
          std::printf("%-13s %-11s %-36s %7.3f %7.3f %7.3f %8.1f %9.1f\n", seq.name.c_str(), set_of(seq).c_str(), r.tracker.c_str(),
                      r.scores.success_rate, r.scores.auc, r.scores.precision20, r.scores.mean_centre_error, r.fps);
        }
      }
      if (!plots.empty()) {
        std::vector<otb::Curve> curves;
        for (const auto& r : all.back()) curves.push_back({r.tracker, r.scores});
        otb::write_plots(std::filesystem::path(plots) / (seq.name + ".png"), seq.name, curves);
      }
    }
    if (interrupted) {
      spdlog::warn("{}: stopping after {} of {} sequences; the summary below covers those, no --json, --markdown or overall plot is written",
                   StopSignals::name(interrupted), all.size(), sequences.size());
      sequences.resize(all.size());
      if (sequences.empty()) throw ExitStatus{128 + interrupted};
    }
    // Per set (tuning, validation, other), then all of them when there is more than one set; each sequence
    // weighs the same (as the anchors in shared/data were taken), and the spread says how far one
    // sequence can move the mean.
    std::vector<SetSummary> summaries;
    for (const std::string set : {"tuning", "validation", "other"})
      if (std::any_of(sequences.begin(), sequences.end(), [&](const otb::Sequence& s) { return set_of(s) == set; }))
        summaries.push_back(summarise(set, sequences, all));
    if (summaries.size() > 1) summaries.push_back(summarise("all", sequences, all));
    for (const SetSummary& m : summaries) {
      std::printf("%s: %zu sequences (%s)\n", m.set.c_str(), m.sequences.size(), fmt::format("{}", fmt::join(m.sequences, ", ")).c_str());
      if (by_vot) {
        std::printf("%-13s %-36s %7s %8s %7s %7s %9s\n", ("mean " + m.set).c_str(), "", "A", "failures", "R", "EAO", "fps med");
        for (std::size_t t = 0; t < m.mean.size(); ++t)
          std::printf("%-13s %-36s %7.3f %8d %7.2f %7.3f %9.1f\n", ("mean " + m.set).c_str(), m.mean[t].tracker.c_str(), m.vot[t].accuracy,
                      m.vot[t].failures, m.vot[t].robustness, m.vot[t].eao, m.mean[t].fps);
        continue;
      }
      std::printf("%-13s %-36s %7s %7s %7s %8s %9s %7s %7s %7s\n", ("mean " + m.set).c_str(), "", "SR>0.5", "AUC", "P@20", "CLE px",
                  "fps med", "AUC min", "max", "sd");
      for (std::size_t t = 0; t < m.mean.size(); ++t) {
        const Run& r = m.mean[t];
        std::printf("%-13s %-36s %7.3f %7.3f %7.3f %8.1f %9.1f %7.3f %7.3f %7.3f\n", ("mean " + m.set).c_str(), r.tracker.c_str(),
                    r.scores.success_rate, r.scores.auc, r.scores.precision20, r.scores.mean_centre_error, r.fps, m.auc[t].min, m.auc[t].max,
                    m.auc[t].stddev);
      }
      if (!m.ablation.empty()) std::printf("%s\n", m.ablation.c_str());
    }
    for (const std::string& warning : coverage)
      if (!warning.empty()) std::printf("warning: %s\n", warning.c_str());
    if (interrupted) throw ExitStatus{128 + interrupted};
    if (!json.empty()) write_text_file(json, json_text(to_json(sequences, all, summaries, coverage), 2) + "\n", "--json");
    if (!markdown.empty()) write_text_file(markdown, to_markdown(sequences, all, summaries, coverage), "--markdown");
    if (!plots.empty()) {
      std::vector<otb::Curve> mean;
      for (const Run& r : summaries.back().mean) mean.push_back({r.tracker, r.scores});
      otb::write_plots(std::filesystem::path(plots) / "overall.png", fmt::format("{} sequences", sequences.size()), mean);
      spdlog::info("plots written to {}", plots);
    }
  }
};

}  // namespace

void add_eval_track_command(CLI::App& eval) {
  auto state = std::make_shared<EvalTrackCommand>();
  auto* cmd = eval.add_subcommand("track", "OTB success/precision (or VOT accuracy/robustness/EAO) of the tracker on OTB or VOT sequences");
  cmd->add_option("SEQ_DIR", state->roots, "sequence folders: img/ + groundtruth_rect.txt (OTB) or groundtruth.txt (VOT)")->required();
  cmd->add_flag("--anchors", state->anchors, "also run OpenCV's MIL, KCF and CSRT on the same frames");
  cmd->add_option("--split", state->split,
                  "all, tuning or validation: keep only the sequences of that set of the fixed split of shared/data/tracking "
                  "(docs/benchmarks.md); results are summarised per set either way")
      ->capture_default_str();
  cmd->add_option("--models", state->models,
                  "Kalman models to score side by side (cv, ca, imm, off; comma-separated), in place of --kalman and no prediction; "
                  "the ablation compares the first with off when off is among them")
      ->delimiter(',');
  cmd->add_option("--set", state->sets, "KEY=VALUE: any configuration key (repeatable), e.g. --set track.kalman.gate=6");
  cmd->add_option("--json", state->json, "write every score, per sequence and per set, as JSON");
  cmd->add_option("--markdown", state->markdown, "write the per-set summaries and the AUC per sequence as markdown tables");
  cmd->add_option("--plots", state->plots, "folder for success and precision plots (PNG), per sequence and overall");
  cmd->add_option("--protocol", state->protocol_name,
                  "otb: one pass from the first frame, success and precision; vot: VOT's reset-based protocol (re-initialised 5 "
                  "frames after a failure, 10-frame burn-in): accuracy, failures, robustness (failures per 100 frames), EAO")
      ->capture_default_str();
  cmd->add_option("--frame-step", state->frame_step, "track every N-th frame only (a robot at 1/N of the frame rate)")
      ->check(CLI::Range(1, 30))->capture_default_str();
  cmd->add_option("--seeds", state->seeds, "FCT: score the mean of N runs, seeds --seed .. --seed + N - 1 (its features are random)")
      ->check(CLI::Range(1, 1000))->capture_default_str();
  state->track.add_to(*cmd);
  state->device.add_to(*cmd);
  cmd->callback([state] { state->run(); });
}

}  // namespace aquavis::cli
