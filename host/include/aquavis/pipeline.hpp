// The robot's job on one device: enhance each frame (MSRCR), detect in the idle mode (reduced frame,
// every n-th frame) until a region large enough persists, then track it (FCT with Kalman prediction)
// from the detected box, and go back to detection when the track is lost.
// Each frame crosses the bus once: the enhancer uploads it (or the pipeline, with enhancement off) and
// the detector and the tracker read that device image. The enhanced frame comes back only when asked
// (last_enhanced()) or when the tracker reads host pixels (the siam tracker, in track mode: downloaded
// in the enhancer's submission).
// With a stereo source (set_stereo, then process(left, right, t)) the left frame runs through the same
// stages, and a disparity map of the rectified pair gives each region's and the track box's range and
// the altitude (docs/pipeline.md, "Stereo source: range and altitude").
#pragma once
#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "aquavis/depth.hpp"
#include "aquavis/detector.hpp"
#include "aquavis/enhancer.hpp"
#include "aquavis/guidance.hpp"
#include "aquavis/reference/stereo_sgm.hpp"
#include "aquavis/tracker.hpp"

namespace aquavis {

class StereoDepth;

// The tracker of the track mode. Add a kind here, its name in config.cpp's table, and its factory in
// make_tracker(); the command line's --tracker and the YAML key track.tracker take the names from there.
enum class TrackerKind {
  fct,   // fast compressive tracker with Kalman prediction (FctParams)
  siam,  // SiamRPN-style tracker (SiamParams)
  nano,  // NanoTrack v2, trained weights through OpenCV DNN (NanoParams)
};

struct PipelineParams {
  // Defined in pipeline.cpp: with the constructor inline, GCC 12 (-O3) reports a false
  // -Wmaybe-uninitialized on `params = PipelineParams{}` and on PipelineParams temporaries.
  PipelineParams();

  bool enhance = true;
  MsrcrParams msrcr;
  DetectorParams detect = idle_detector();
  int detect_every = 1;          // idle mode: detect on every n-th frame (the others report no regions)
  int wake_frames = 3;           // the target must be found on this many detection frames in a row...
  std::int64_t wake_area = 100;  // ...with at least this many full-frame pixels
  FctParams track;
  // While tracking the detector keeps running: a track whose box overlaps no moving region for this many
  // frames in a row has drifted onto the background (FCT's classic failure: its classifier then learns
  // the background and stays confident), and the pipeline goes back to detection. 0 switches it off.
  // Measured on the synthetic scene (mean IoU of the tracked frames with the fish): off 0.03 (the track
  // drifted by frame 15 and stayed confident), 15 frames 0.18, 5 frames 0.43, 3 frames 0.49.
  int verify_frames = 3;
  GuidanceParams guidance;
  // The learned tracker by default (its model ships): on sequences nobody tuned on it beat CSRT by 0.12
  // mean AUC where FCT stayed below it (docs/benchmarks.md, "Tracking: tuning and validation sets");
  // fct is the fast choice (a fraction of a millisecond a frame against nano's ~15 ms on 2 CPU cores).
  TrackerKind tracker = TrackerKind::nano;
  // The siam tracker's own parameters. Its motion model and states are shared with FCT's: make_tracker
  // takes kalman, process_noise, measurement_noise and max_predicted from `track`, not from here.
  SiamParams siam;
  // The nano tracker's; its max_predicted comes from `track` as siam's does.
  NanoParams nano;
  // The stereo matcher of a stereo source (aquavis/stereo_depth.hpp): range to the target, altitude.
  reference::SgmParams stereo;
  int stereo_every = 1;  // a stereo source: match every n-th frame (the others report no range)
  // The visual altimeter's region, x, y, w, h as fractions of the frame: the bottom-centre, where a
  // forward-looking camera tilted down sees the seabed (param_ranges.cpp says why).
  std::array<double, 4> altimeter_region{0.25, 0.75, 0.5, 0.25};

  bool operator==(const PipelineParams&) const = default;

  // The detector of the idle mode: half resolution (the earlier prototype detected at 160x120).
  static DetectorParams idle_detector() {
    DetectorParams d;
    d.downscale = 2;
    return d;
  }
};

// Throws Error(invalid_argument) naming the offending parameter.
void validate(const PipelineParams& params);

// The tracker `params.tracker` on `device` (which must outlive it).
std::unique_ptr<Tracker> make_tracker(Device& device, const PipelineParams& params);
// The siam tracker's parameters as make_tracker uses them: params.siam with the motion model and
// max_predicted of params.track.
SiamParams effective_siam(const PipelineParams& params);
// The nano tracker's: params.nano with max_predicted of params.track.
NanoParams effective_nano(const PipelineParams& params);

enum class PipelineMode { detect, track };
std::string_view to_string(PipelineMode mode);

struct PipelineFrame {
  int index = 0;       // 0-based
  double t = 0;        // the frame's capture time (s), as given
  PipelineMode mode = PipelineMode::detect;  // the mode this frame was processed in
  bool detected = false;                     // detect mode: the detector ran on this frame
  std::vector<reference::Region> regions;    // detect mode: full-frame regions
  std::optional<TrackResult> track;          // track mode (the frame that wakes the tracker included)
  std::string tracker;                       // with a track: Tracker::describe() of the tracker that ran
  std::optional<Guidance> guidance;          // from the track box, unless the track is lost
  // A stereo source, on the frames the matcher ran on (stereo = true): depth statistics of each region
  // (in the order of `regions`), of the track box (unless the track is lost) and of the altimeter
  // region; nullopt where a box holds no valid disparity.
  bool stereo = false;
  std::vector<std::optional<DepthStats>> region_ranges;
  std::optional<DepthStats> track_range;
  std::optional<DepthStats> altitude;
  double enhance_ms = 0, detect_ms = 0, track_ms = 0, stereo_ms = 0, total_ms = 0;
};

// The altimeter region of `params` in pixels of a width x height frame.
Box altimeter_box(const PipelineParams& params, int width, int height);

// Thread-compatible: one thread at a time per pipeline; pipelines on one device may run on several
// threads at once (tests/parity/concurrency_test.cpp).
class Pipeline {
 public:
  Pipeline(Device& device, PipelineParams params);
  ~Pipeline();
  // Throws Error(invalid_argument) when a frame's size or channels differ from the first frame's.
  PipelineFrame process(ConstImageView frame, double t);
  // A stereo source: pairs rectified for a rig whose disparity-to-depth matrix is `q` (4 x 4, row-major,
  // [X Y Z W] = Q [x y d 1], as cv::stereoRectify gives it). Enables process(left, right, t).
  void set_stereo(const std::array<double, 16>& q);
  bool has_stereo() const { return stereo_q_.has_value(); }
  // One rectified pair: the stages run on `left`; on every params.stereo_every-th pair the disparity
  // (StereoDepth, on this pipeline's device) gives the ranges and the altitude. With
  // guidance.range_setpoint > 0, forward/back hold the track box's range: this frame's, or on the frames
  // between two matched ones the last matched frame's while the same track goes on. Throws
  // Error(invalid_argument) without set_stereo, or when `right` differs from `left` in size or channels.
  PipelineFrame process(ConstImageView left, ConstImageView right, double t);
  PipelineMode mode() const { return mode_; }
  // Tracker::describe() of the tracker the pipeline wakes: "nano (OpenCV DNN on the CPU)", "fct", ...
  const std::string& tracker_name() const { return tracker_name_; }
  // The detector's region of interest (255 inside, 0 outside, the frame's size); see Detector::set_roi.
  void set_roi(ConstImageView roi);
  // The last detection (its mask when params.detect.download_mask); from the last frame with detected = true.
  const Detection& last_detection() const { return detection_; }
  // The last frame as the stages saw it (enhanced; empty when enhancement is off). Downloaded from the
  // device on the first call after each process() (one submission), unless that frame already brought
  // it back; frames whose caller does not ask are never downloaded.
  const HostImage& last_enhanced() const;
  // Device time of every submission the last process() made, in order (enhance or the raw frame's
  // upload, track, detect); empty on the CPU backend. A later last_enhanced() download is not in it, nor
  // the stereo matcher's submissions (PipelineFrame::stereo_ms is their wall time).
  const std::vector<DispatchTiming>& last_timings() const { return timings_; }

 private:
  PipelineFrame process_frame(ConstImageView frame, const ConstImageView* right, double t);
  // The disparity of the pair and the depth statistics of every box in `out`.
  void measure_depth(ConstImageView left, ConstImageView right, PipelineFrame& out);
  // The frame on the device, once: enhanced, or with enhancement off uploaded as it is (one submission).
  TrackerFrame upload(ConstImageView frame, PipelineFrame& out);
  void keep_timings(const std::vector<DispatchTiming>& timings);

  Device& device_;
  PipelineParams params_;
  std::unique_ptr<FrameEnhancer> enhancer_;
  std::unique_ptr<Detector> detector_;
  std::unique_ptr<Tracker> tracker_;
  std::string tracker_name_;  // tracker_->describe(), for every tracked frame
  std::unique_ptr<DeviceImage> raw_;  // enhancement off: the frame on the device
  std::unique_ptr<Stream> stream_;    // enhancement off: the raw frame's upload
  mutable HostImage enhanced_;        // the last enhanced frame, when downloaded (enhanced_current_)
  mutable bool enhanced_current_ = false;
  bool enhanced_on_device_ = false;   // the enhancer holds the last frame's result
  std::vector<DispatchTiming> timings_;
  Detection detection_;
  PipelineMode mode_ = PipelineMode::detect;
  int index_ = 0, streak_ = 0, detect_count_ = 0, unconfirmed_ = 0;
  std::optional<std::array<double, 16>> stereo_q_;
  std::unique_ptr<StereoDepth> stereo_depth_;
  int stereo_count_ = 0;
  // The track box's range on the last matched frame, for guidance on the frames until the next one;
  // forgotten when the track ends.
  std::optional<double> held_range_;
};

}  // namespace aquavis
