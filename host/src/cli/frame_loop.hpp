// The one frame loop of `run`, `detect`, `track` and `enhance`: frames from a source to the command's
// callback, then its outputs closed and its summary printed, with one set of rules for what goes wrong
// on the way (docs/pipeline.md, "Bad input"):
//  - a file of an image sequence that cannot be decoded is skipped: warned with its frame number,
//    counted, and handed to the command as a skipped slot, so a command that writes a row per frame
//    keeps its rows aligned with the input;
//  - an input lost mid-run (io::InputLost: a camera or stream that dropped past its reconnects, a
//    truncated video) ends the loop: what was written is kept, the summary printed, exit 6;
//  - SIGINT (Ctrl-C) or SIGTERM ends it after the current frame: summary, exit 130 (143);
//  - any other error ends it too: outputs closed, summary printed, then the error;
//  - an output that could not be written (disk full) is an error (exit 3), never a short file;
//  - a frame the process has no memory for (std::bad_alloc) is an error naming the frame and its size
//    (exit 2, as the GPU backends' size checks), not "unexpected failure".
// Frame numbers are 1-based positions in the input, corrupt files included, so they match the file
// names, `t` and a sequence's ground truth.
#pragma once
#include <fstream>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "aquavis/io.hpp"

namespace aquavis::cli {

// One position of the input: a decoded frame, or a corrupt file that was skipped.
struct FrameSlot {
  int number = 0;                    // 1-based position in the input, corrupt files included
  const io::Frame* frame = nullptr;  // nullptr: skipped (the file cannot be decoded)
  std::string_view error;            // why it was skipped
};

enum class LoopEnd { end_of_input, interrupted, input_lost, error };

struct LoopResult {
  LoopEnd end = LoopEnd::end_of_input;
  int frames = 0;            // decoded frames handed to the callback
  std::vector<int> corrupt;  // the numbers of the skipped ones
  int signal = 0;            // LoopEnd::interrupted: which one
  int exit_code() const;     // 0; 6 for a lost input; 128 + the signal
  // "end of input", "interrupted by SIGINT (Ctrl-C)", "input lost", "stopped by the error below"
  std::string reason() const;
  // "" or "2 corrupt frame(s) skipped (frames 4, 15)"
  std::string corrupt_note() const;
};

struct FrameLoopOptions {
  std::string input;    // how messages name the input
  int max_frames = 0;   // stop after this many decoded frames; 0: all
  bool progress = true; // the progress line on stderr
};

struct FrameHandlers {
  // Every slot in order. A throw ends the loop as an error.
  std::function<void(const FrameSlot&)> on_frame;
  // The progress line's status after a frame ("mode track"); optional.
  std::function<std::string()> status;
  // Finishes the outputs; throws Error(io) when one could not be written. Called once at every end.
  std::function<void()> close;
  // The command's summary, after close, at every end (also an error's).
  std::function<void(const LoopResult&)> report;
};

// Runs the loop to its end. Returns for a complete run; throws ExitStatus for an interrupted or lost one
// (after the summary), the error that ended it, or Error(io) "INPUT: no decodable frames" when the
// input ended without one.
void run_frame_loop(io::FrameSource& source, const FrameLoopOptions& options, const FrameHandlers& handlers);

// A text file written a line at a time, each line flushed as written so a run that stops in any way
// leaves complete lines only. A failed write is an Error(io) naming the file, not a silently short file.
class LineFile {
 public:
  LineFile() = default;  // no file: write() must not be called
  // Creates (truncates) `path`; throws Error(io) "PATH: cannot write[ what]".
  explicit LineFile(const std::string& path, const std::string& what = {});
  bool is_open() const { return out_.is_open(); }
  void write(const std::string& line);  // adds the newline
  void close();                         // throws Error(io) when the last flush failed; safe twice

 private:
  void check();
  std::string path_;
  std::ofstream out_;
  int lines_ = 0;
  bool failed_ = false;
};

}  // namespace aquavis::cli
