#include "aquavis/vot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "aquavis/error.hpp"

namespace aquavis::vot {

std::vector<Frame> run(const std::vector<std::optional<Box>>& truth, const std::function<void(std::size_t, const Box&)>& init,
                       const std::function<std::optional<Box>(std::size_t)>& update) {
  std::vector<Frame> frames(truth.size());
  std::size_t next_init = 0;  // the frame to (re-)initialise on
  bool running = false;
  bool any = false;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (!running && i >= next_init) {
      if (!truth[i]) {
        frames[i].kind = FrameKind::unannotated;
        continue;  // wait for an annotated frame
      }
      init(i, *truth[i]);
      frames[i] = {FrameKind::init, 1.0};
      running = any = true;
      continue;
    }
    if (!running) continue;  // skipped after a failure
    const std::optional<Box> box = update(i);
    if (!truth[i]) {
      frames[i].kind = FrameKind::unannotated;
      continue;
    }
    const double overlap = box ? iou(*box, *truth[i]) : 0.0;
    if (overlap <= 0.0) {
      frames[i].kind = FrameKind::failure;
      running = false;
      next_init = i + kSkipFrames;
    } else {
      frames[i] = {FrameKind::tracked, overlap};
    }
  }
  if (!any) throw Error(ErrorKind::invalid_argument, "VOT protocol: no frame of the sequence is annotated");
  return frames;
}

namespace {

double accuracy_of(const std::vector<Frame>& run, int* frames) {
  double sum = 0;
  int n = 0, since_init = kBurnIn;
  for (const Frame& f : run) {
    if (f.kind == FrameKind::init) since_init = 0;
    const bool burning = since_init < kBurnIn;
    if (f.kind == FrameKind::init || f.kind == FrameKind::tracked || f.kind == FrameKind::failure ||
        f.kind == FrameKind::unannotated)
      ++since_init;
    if (f.kind == FrameKind::tracked && !burning) {
      sum += f.overlap;
      ++n;
    }
  }
  *frames = n;
  return n ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

constexpr double kUnannotated = -1.0;  // in a fragment: a frame with no truth, left out of its means

// The fragments of a run: IoU per frame from an initialisation (index 0) on; NaN past the end of the
// sequence; 0 from a failure on. Each padded to `length`.
void add_fragments(const std::vector<Frame>& run, std::size_t length, std::vector<std::vector<double>>& out) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < run.size(); ++i) {
    if (run[i].kind != FrameKind::init) continue;
    std::vector<double> f(length, nan);
    bool failed = false;
    for (std::size_t j = i; j < run.size() && j - i < length; ++j) {
      if (j > i && run[j].kind == FrameKind::init) break;  // the next fragment's start: this one failed before
      const Frame& fr = run[j];
      failed = failed || fr.kind == FrameKind::failure;
      f[j - i] = failed ? 0.0 : fr.kind == FrameKind::unannotated ? kUnannotated : fr.kind == FrameKind::init ? 1.0 : fr.overlap;
    }
    if (failed)
      for (double& v : f)
        if (std::isnan(v)) v = 0.0;
    out.push_back(std::move(f));
  }
}

double eao_of(const std::vector<std::vector<Frame>>& runs) {
  std::size_t length = 0;
  for (const auto& r : runs) length = std::max(length, r.size());
  length = std::max<std::size_t>(length, kEaoHigh + 1);
  std::vector<std::vector<double>> fragments;
  for (const auto& r : runs) add_fragments(r, length, fragments);
  double sum = 0;
  int points = 0;
  for (int ns = kEaoLow; ns <= kEaoHigh; ++ns) {
    double curve = 0;
    int count = 0;
    for (const auto& f : fragments) {
      if (std::isnan(f[std::size_t(ns)])) continue;
      double sum_k = 0;
      int annotated = 0;
      for (int k = 1; k <= ns; ++k)
        if (f[std::size_t(k)] != kUnannotated) {
          sum_k += f[std::size_t(k)];
          ++annotated;
        }
      if (!annotated) continue;
      curve += sum_k / annotated;
      ++count;
    }
    if (count) {
      sum += curve / count;
      ++points;
    }
  }
  return points ? sum / points : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

Scores score(const std::vector<Frame>& run) { return score(std::vector<std::vector<Frame>>{run}); }

Scores score(const std::vector<std::vector<Frame>>& runs) {
  Scores s;
  double accuracy_sum = 0;
  int accurate = 0;
  for (const auto& r : runs) {
    s.frames += int(r.size());
    int frames = 0;
    const double a = accuracy_of(r, &frames);
    s.accuracy_frames += frames;
    if (!std::isnan(a)) {
      accuracy_sum += a;
      ++accurate;
    }
    for (const Frame& f : r) s.failures += f.kind == FrameKind::failure;
  }
  s.accuracy = accurate ? accuracy_sum / accurate : std::numeric_limits<double>::quiet_NaN();
  s.robustness = s.frames ? 100.0 * s.failures / s.frames : 0.0;
  s.eao = eao_of(runs);
  return s;
}

}  // namespace aquavis::vot
