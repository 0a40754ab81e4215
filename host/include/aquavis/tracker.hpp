// Single-target trackers: box, score and state for every frame. The box is always inside the image.
#pragma once
#include <memory>
#include <string_view>
#include <string>
#include <vector>

#include "aquavis/box.hpp"
#include "aquavis/device.hpp"
#include "aquavis/fct_params.hpp"
#include "aquavis/nano_params.hpp"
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

// A frame for a tracker: on the tracker's device (finished: written by work that has completed, so
// any stream may read it; read during the call only), and the same pixels on the host when the caller
// has them. A tracker that reads host pixels (uses_host_pixels()) downloads the frame itself when
// `host` is empty.
struct TrackerFrame {
  explicit TrackerFrame(const DeviceImage& on_device, ConstImageView on_host = {}) : image(on_device), host(on_host) {}
  const DeviceImage& image;
  ConstImageView host;  // data == nullptr: none
};

// Thread-compatible: one thread at a time per tracker; trackers on one device may run on several
// threads at once (tests/parity/concurrency_test.cpp).
class Tracker {
 public:
  virtual ~Tracker() = default;
  // Starts on `frame` (8-bit grey or B,G,R) with `box` (may be fractional; clipped to the frame). Throws
  // Error(invalid_argument) when the box is not finite, has no area, or does not overlap the frame.
  virtual TrackResult init(const TrackerFrame& frame, const Box& box) = 0;
  // Throws Error(invalid_argument) when the frame's size or channels differ from the first frame's.
  virtual TrackResult update(const TrackerFrame& frame) = 0;
  // Host frames: uploaded into the tracker's own device image, in the same submission as the frame's
  // work, then as above. (Derived classes bring these in with `using Tracker::init, Tracker::update;`.)
  TrackResult init(ConstImageView frame, const Box& box);
  TrackResult update(ConstImageView frame);
  // Device time of the last init or update, every submission it made (empty on the CPU backend).
  virtual std::vector<DispatchTiming> last_timings() const = 0;
  // True when the tracker reads the frame's host pixels: a caller that has them (or can download them
  // in a submission it makes anyway) should pass TrackerFrame::host.
  virtual bool uses_host_pixels() const { return false; }
  // Which tracker this is and what runs it, for logs and the run JSONL: "fct", "siam (hand-made
  // features)", "nano (aquavis kernels on vulkan ...)".
  virtual std::string describe() const = 0;

 protected:
  // Checks a host frame as update would (started, the first frame's desc; nothing when `starting`) and
  // records its upload into the tracker's own device image on the stream the frame's work goes to.
  virtual const DeviceImage& upload_host_frame(ConstImageView frame, bool starting) = 0;
  // Throws Error(invalid_argument) when `frame.host` is given with another desc than `frame.image`.
  static void check_frame(const TrackerFrame& frame);
};

// The Fast Compressive Tracker with Kalman prediction; its per-frame work (integral image, search,
// scoring, training features) runs on `device`, which must outlive the tracker.
std::unique_ptr<Tracker> make_fct_tracker(Device& device, const FctParams& params);

// The SiamRPN-style tracker (siam_params.hpp): crop features and correlations on `device`, proposal
// selection on the host.
std::unique_ptr<Tracker> make_siam_tracker(Device& device, const SiamParams& params);

// The learned Siamese tracker (nano_params.hpp): NanoTrack v2 through OpenCV DNN on the host CPU; the
// device only hands the frames over. Throws Error(io) / Error(invalid_argument) naming the model file
// when params.model cannot be loaded, Error(invalid_argument) in a build without DNN.
std::unique_ptr<Tracker> make_nano_tracker(Device& device, const NanoParams& params);

}  // namespace aquavis
