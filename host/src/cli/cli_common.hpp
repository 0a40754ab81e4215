// Pieces shared by the subcommands: device options, exit codes, the progress line.
#pragma once
#include <CLI/CLI.hpp>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "aquavis/device.hpp"

namespace aquavis::cli {

// Throws Error(io) "OPTION PATH: cannot write: no folder DIR" when the folder of an output file the
// command will write at its end does not exist: a long run finds that out before, not after it.
void check_output_folder(const std::string& path, const char* option);

// Writes `text` to `path` through a hidden temporary file in the same folder and a rename, so that a
// failure (a full disk) leaves any earlier file whole and no temporary behind; a device or a pipe
// (/dev/stdout) is written in place. Every write and the close are checked. Throws Error(io)
// "OPTION PATH: cannot write ...".
void write_text_file(const std::string& path, const std::string& text, const char* option);

// Documented in README.md and docs/cli.md.
enum ExitCode : int {
  exit_ok = 0,
  exit_failure = 1,        // a device or internal failure
  exit_usage = 2,          // bad command line
  exit_io = 3,             // a missing, unreadable or unwritable file, folder or video
  exit_no_backend = 4,     // the requested backend or device does not exist here
  exit_timeout = 5,        // a device did not finish in time
  exit_input_lost = 6,     // the input stopped mid-run: a camera or stream dropped, a video was truncated
  exit_interrupted = 130,  // Ctrl-C (SIGINT); SIGTERM gives 143
};

// Thrown by a command that has finished its work and its report but must end with this exit code.
struct ExitStatus {
  int code = exit_ok;
};

struct DeviceOptions {
  std::string backend;  // empty = default choice
  int index = 0;
  void add_to(CLI::App& app);
  // Opens the chosen device and logs which one it is and why.
  std::unique_ptr<Device> open() const;
};

// "frames 120/450  31.2 fps  ETA 10 s" on one self-overwriting stderr line, with an optional status
// ("mode track") at its end.
class Progress {
 public:
  Progress(std::optional<int> total, bool enabled);
  void tick(std::string_view status = {});
  void done();

 private:
  std::optional<int> total_;
  bool enabled_;
  int count_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_print_{};
};

void add_devices_command(CLI::App& app);
void add_enhance_command(CLI::App& app);
void add_run_command(CLI::App& app);
void add_config_command(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_detect_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_track_command(CLI::App& app);
void add_eval_detect_command(CLI::App& eval);  // under `eval`
void add_eval_track_command(CLI::App& eval);   // under `eval`
void add_eval_stereo_command(CLI::App& eval);  // under `eval`
void add_stereo_command(CLI::App& app);
void add_scene_command(CLI::App& app);
void add_calibrate_command(CLI::App& app);

// Parses "5,24,48" into floats; throws CLI::ValidationError naming the option on bad input.
std::vector<float> parse_float_list(const std::string& text, const char* option);

}  // namespace aquavis::cli
