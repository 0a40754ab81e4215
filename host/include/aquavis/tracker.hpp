// Single-target trackers: box, score and state for every frame. The box is always inside the image.
#pragma once
#include <memory>
#include <string_view>

#include "aquavis/box.hpp"
#include "aquavis/device.hpp"
#include "aquavis/fct_params.hpp"
#include "aquavis/siam_params.hpp"

namespace aquavis {

enum class TrackState {
  tracking,   // the target was found with a score at or above the tracker's threshold
  predicted,  // low score: the box coasts on the motion prediction and the model does not learn
  lost,       // too many predicted frames in a row: the box stays put until the tracker is started again
};
std::string_view to_string(TrackState state);

struct TrackResult {
  Box box;           // pixel coordinates, (x, y) the top-left corner, 0-based
  double score = 0;  // confidence, about 1 while the target looks as it did (FCT: the box's naive-Bayes
                     // log-likelihood ratio over its typical value on the tracked frames)
  TrackState state = TrackState::tracking;
};

class Tracker {
 public:
  virtual ~Tracker() = default;
  // Starts on `frame` (8-bit grey or B,G,R) with `box` (may be fractional; clipped to the frame). Throws
  // Error(invalid_argument) when the box is not finite, has no area, or does not overlap the frame.
  virtual TrackResult init(ConstImageView frame, const Box& box) = 0;
  // Throws Error(invalid_argument) when the frame's size or channels differ from the first frame's.
  virtual TrackResult update(ConstImageView frame) = 0;
};

// The Fast Compressive Tracker with Kalman prediction; its per-frame work (integral image, search,
// scoring, training features) runs on `device`, which must outlive the tracker.
std::unique_ptr<Tracker> make_fct_tracker(Device& device, const FctParams& params);

// The SiamRPN-style tracker (siam_params.hpp): crop features and correlations on `device`, proposal
// selection on the host.
std::unique_ptr<Tracker> make_siam_tracker(Device& device, const SiamParams& params);

}  // namespace aquavis
