#include "frame_loop.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <new>
#include <optional>

#include "aquavis/error.hpp"
#include "cli_common.hpp"
#include "stop_signals.hpp"

namespace aquavis::cli {

int LoopResult::exit_code() const {
  switch (end) {
    case LoopEnd::interrupted: return 128 + signal;
    case LoopEnd::input_lost: return exit_input_lost;
    case LoopEnd::end_of_input:
    case LoopEnd::error: break;
  }
  return exit_ok;
}

std::string LoopResult::reason() const {
  switch (end) {
    case LoopEnd::interrupted: return "interrupted by " + StopSignals::name(signal);
    case LoopEnd::input_lost: return "input lost";
    case LoopEnd::error: return "stopped by the error below";
    case LoopEnd::end_of_input: break;
  }
  return "end of input";
}

std::string LoopResult::corrupt_note() const {
  if (corrupt.empty()) return {};
  constexpr std::size_t listed = 10;  // a folder of broken files should not print a page of numbers
  std::string note = std::to_string(corrupt.size()) + " corrupt frame(s) skipped (frame" + (corrupt.size() > 1 ? "s " : " ");
  for (std::size_t i = 0; i < std::min(corrupt.size(), listed); ++i) note += (i ? ", " : "") + std::to_string(corrupt[i]);
  return note + (corrupt.size() > listed ? ", ...)" : ")");
}

void run_frame_loop(io::FrameSource& source, const FrameLoopOptions& options, const FrameHandlers& handlers) {
  const std::optional<int> count = source.frame_count();
  const std::optional<int> total = options.max_frames > 0 && count ? std::min(*count, options.max_frames)
                                   : options.max_frames > 0        ? std::optional<int>(options.max_frames)
                                                                   : count;
  Progress progress(total, options.progress);
  LoopResult result;
  const StopSignals stop;
  // Outputs closed and the summary printed on every path; a failed close is reported after the summary.
  auto finish = [&] {
    progress.done();
    std::exception_ptr close_error;
    try {
      if (handlers.close) handlers.close();
    } catch (...) {
      close_error = std::current_exception();
      result.end = LoopEnd::error;
    }
    if (handlers.report) handlers.report(result);
    if (close_error) std::rethrow_exception(close_error);
  };
  try {
    for (int number = 1;; ++number) {
      if (const int sig = stop.received()) {
        spdlog::warn("{}: stopping after {} frames", StopSignals::name(sig), result.frames);
        result.end = LoopEnd::interrupted;
        result.signal = sig;
        break;
      }
      if (options.max_frames > 0 && result.frames >= options.max_frames) break;
      std::optional<io::Frame> frame;
      try {
        frame = source.next();
      } catch (const std::bad_alloc&) {
        throw Error(ErrorKind::invalid_argument, options.input + ": frame " + std::to_string(number) +
                                                     " is too large for the memory this process may use (out of memory while decoding it)");
      } catch (const io::InputLost& e) {
        spdlog::error("input lost: {}", e.what());
        result.end = LoopEnd::input_lost;
        break;
      } catch (const Error& e) {
        // Only a file of a sequence can be skipped: a video, camera or stream has no next file to go on
        // to (a broken one is lost, above), and a single image is the whole input.
        if (e.kind() != ErrorKind::io || source.kind() != io::MediaKind::folder) throw;
        spdlog::warn("skipping frame {}: {}", number, e.what());
        result.corrupt.push_back(number);
        handlers.on_frame(FrameSlot{number, nullptr, e.what()});
        continue;
      }
      if (!frame) break;
      ++result.frames;
      try {
        handlers.on_frame(FrameSlot{number, &*frame, {}});
      } catch (const std::bad_alloc&) {
        // Whatever backend ran out: the message names the frame and its size, not "std::bad_alloc".
        throw Error(ErrorKind::invalid_argument, options.input + ": frame " + std::to_string(number) + " (" + to_string(frame->image.desc) +
                                                     ") is too large for the memory this process may use (out of memory while processing it)");
      }
      progress.tick(handlers.status ? handlers.status() : std::string());
    }
  } catch (...) {
    result.end = LoopEnd::error;
    try {
      finish();
    } catch (...) {  // the error that stopped the loop is the one to report
    }
    throw;
  }
  if (result.frames == 0 && result.end == LoopEnd::end_of_input) {
    progress.done();
    if (handlers.close) handlers.close();
    throw Error(ErrorKind::io, options.input + ": no decodable frames");
  }
  finish();
  if (const int code = result.exit_code()) throw ExitStatus{code};
}

LineFile::LineFile(const std::string& path, const std::string& what) : path_(path) {
  errno = 0;
  out_.open(path, std::ios::out | std::ios::trunc);
  if (!out_)
    throw Error(ErrorKind::io, path + ": cannot write" + (what.empty() ? "" : " " + what) + (errno ? std::string(": ") + std::strerror(errno) : ""));
}

void LineFile::write(const std::string& line) {
  // One write and a flush per line: a run that stops in any way leaves complete lines only.
  const HoldStopSignals whole_line;
  out_ << line + "\n" << std::flush;
  check();
  ++lines_;
}

void LineFile::close() {
  if (!out_.is_open()) return;
  out_.close();
  if (!failed_) check();  // a failed write was reported when it happened
}

void LineFile::check() {
  if (out_) return;
  failed_ = true;
  throw Error(ErrorKind::io, path_ + ": cannot write (disk full?) after " + std::to_string(lines_) + " lines");
}

}  // namespace aquavis::cli
