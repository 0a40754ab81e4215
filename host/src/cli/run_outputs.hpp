// The files `aquavis run` writes as it goes: JSON lines (flushed per frame), the annotated video or
// frames, the foreground masks, the enhanced frames. All are opened before the first frame, so a bad
// path fails before any work, and closed on every exit path (the destructor closes too). A write that
// fails (disk full) is an Error(io), also when it shows only as the files are closed.
#pragma once
#include <memory>
#include <optional>
#include <string>

#include "aquavis/io.hpp"
#include "aquavis/pipeline.hpp"
#include "frame_loop.hpp"

namespace aquavis::cli {

struct RunOutputPaths {
  std::string json;      // JSON lines; empty: none
  std::string video;     // annotated frames: a video file (.avi, .mp4, ...) or else a folder of PNGs
  std::string masks;     // folder: one PNG mask per detection frame (255 = foreground)
  std::string enhanced;  // folder: the enhanced frames as the stages saw them
};

class RunOutputs {
 public:
  // `fps`: frame rate of an annotated video (0: 15).
  RunOutputs(const RunOutputPaths& paths, double fps);
  ~RunOutputs();
  RunOutputs(const RunOutputs&) = delete;
  RunOutputs& operator=(const RunOutputs&) = delete;
  // `frame_number`: 1-based position in the input. Throws Error(io) naming the file that cannot be written.
  void write(int frame_number, const io::Frame& frame, const PipelineFrame& r, const Pipeline& pipeline);
  void close();  // throws Error(io) when the JSON lines could not be written; safe to call twice

 private:
  LineFile json_;
  std::unique_ptr<io::FrameSink> video_, masks_, enhanced_;
  bool video_is_file_ = false;
  std::optional<ImageDesc> video_size_;  // a video file keeps its first frame size
};

}  // namespace aquavis::cli
