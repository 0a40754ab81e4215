// What `aquavis run` prints at its end: frames, fps, mode changes, p50/p95/p99 of each stage and end to
// end, the device, the input and why the run ended.
#pragma once
#include <ostream>
#include <string>

#include "aquavis/pipeline.hpp"
#include "latency_histogram.hpp"

namespace aquavis::cli {

struct RunEnd {
  std::string device;  // describe(DeviceInfo)
  std::string input;   // "video file in.avi, t from the stream's timestamps"
  std::string reason;  // "end of input", "interrupted by SIGINT (Ctrl-C)", "input lost", "stopped by an error"
  double seconds = 0;  // wall time of the frame loop
  std::string stereo;  // a stereo source: StereoOptions::describe(); empty: none
};

class RunStats {
 public:
  // One processed frame; `mode_after` is the pipeline's mode once the frame is done.
  void add(const PipelineFrame& r, PipelineMode mode_after, bool enhanced);
  int frames() const { return int(total_ms_.count()); }
  void print(std::ostream& out, const RunEnd& end) const;

  std::string corrupt;     // skipped files of an image sequence: LoopResult::corrupt_note()
  int size_changes = 0;    // pipeline restarts at a new frame size

 private:
  // Constant memory for runs of days (latency_histogram.hpp: p50/p95/p99 within 0.5 %).
  LatencyHistogram enhance_ms_, detect_ms_, track_ms_, stereo_ms_, total_ms_;
  int altitude_frames_ = 0, ranged_tracks_ = 0;  // stereo frames with an altitude, with a track box's range
  int mode_changes_ = 0, track_frames_ = 0;
  PipelineMode last_mode_ = PipelineMode::detect;
};

}  // namespace aquavis::cli
