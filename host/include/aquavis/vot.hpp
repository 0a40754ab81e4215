// The reset-based short-term protocol of VOT2016-2018 (the "baseline" experiment: Kristan et al., "A novel
// performance evaluation methodology for single-target trackers", TPAMI 2016), as the SiamRPN
// underwater-robot paper reports it on VOT2018 (seed 002, section 3.1), beside OTB's one-pass scores
// (otb.hpp):
//   - a tracked frame whose box does not overlap the true box (IoU 0), or that the tracker reports lost,
//     is a failure; the tracker is re-initialised on the true box kSkipFrames frames later;
//   - accuracy: the mean IoU over the tracked frames, leaving out the kBurnIn frames from each
//     (re-)initialisation (the initialisation frame included) and failures;
//   - robustness: failures, and failures per 100 frames;
//   - EAO: the expected average overlap over fragment lengths [kEaoLow, kEaoHigh] (VOT2018's interval):
//     each run from an initialisation to its failure is one fragment, zero after the failure; one that
//     reaches the end of its sequence has no values past it. The curve at length Ns is the mean, over the
//     fragments at least Ns long, of their mean IoU over frames 1..Ns (frame 0, the initialisation, left
//     out); EAO is the curve's mean over the interval.
// Unannotated frames are neither scored nor failures; a re-initialisation waits for an annotated frame.
#pragma once
#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

#include "aquavis/box.hpp"

namespace aquavis::vot {

constexpr int kSkipFrames = 5;
constexpr int kBurnIn = 10;
constexpr int kEaoLow = 100, kEaoHigh = 356;

enum class FrameKind { init, tracked, failure, skipped, unannotated };

struct Frame {
  FrameKind kind = FrameKind::skipped;
  double overlap = 0;  // tracked frames: IoU with the truth
};

// Runs one tracker through a sequence under the protocol: `init(i, box)` starts (or restarts) it on frame
// i with the true box; `update(i)` returns its box on frame i, or nullopt when it reports the target lost.
// Throws Error(invalid_argument) when no frame is annotated.
std::vector<Frame> run(const std::vector<std::optional<Box>>& truth, const std::function<void(std::size_t, const Box&)>& init,
                       const std::function<std::optional<Box>(std::size_t)>& update);

struct Scores {
  int frames = 0;           // in the run
  int accuracy_frames = 0;  // the frames the accuracy averages
  int failures = 0;
  double accuracy = 0;      // NaN when no frame is left after the burn-ins
  double robustness = 0;    // failures per 100 frames
  double eao = 0;           // NaN when no fragment reaches kEaoLow frames
};

// One sequence, or several: accuracy then is the mean of the sequences' accuracies (each sequence weighs
// the same, as the OTB summaries do), failures their sum, robustness failures per 100 of all their
// frames, and EAO over all their fragments.
Scores score(const std::vector<Frame>& run);
Scores score(const std::vector<std::vector<Frame>>& runs);

}  // namespace aquavis::vot
