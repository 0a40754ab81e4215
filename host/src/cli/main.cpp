// aquavis: the command line. Subcommands live in cmd_*.cpp; errors become one message and an exit code.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <iostream>
#include <new>

#include "aquavis/error.hpp"
#include "aquavis/io.hpp"
#include "cli_common.hpp"

using namespace aquavis;

namespace {

int exit_code_for(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::invalid_argument: return cli::exit_usage;
    case ErrorKind::io: return cli::exit_io;
    case ErrorKind::backend_unavailable: return cli::exit_no_backend;
    case ErrorKind::timeout: return cli::exit_timeout;
    case ErrorKind::device: return cli::exit_failure;
  }
  return cli::exit_failure;
}

// stdout is an output like any other: a summary, a report or `config --dump` lost to a full disk (or a
// closed pipe) is an error, not a success. Buffered text shows its failure only when flushed, so this
// flushes and checks once at the end; an earlier failure keeps its own exit code.
int check_standard_output(int code) {
  std::cout.flush();
  const bool failed = std::fflush(stdout) != 0 || std::ferror(stdout) != 0 || !std::cout;
  if (!failed) return code;
  spdlog::error("cannot write standard output (disk full?)");
  return code == cli::exit_ok ? cli::exit_io : code;
}

int run_command(int argc, char** argv) {
  spdlog::set_default_logger(spdlog::stderr_color_mt("aquavis"));
  spdlog::set_pattern("aquavis: %^%l%$: %v");
  CLI::App app{"aquavis: a portable vision pipeline for small underwater robots (Vulkan, OpenCL, CPU)"};
  app.require_subcommand(1);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "more log lines");
  app.set_version_flag("--version", "aquavis 0.1.0");
  cli::add_devices_command(app);
  cli::add_enhance_command(app);
  cli::add_detect_command(app);
  cli::add_track_command(app);
  cli::add_stereo_command(app);
  cli::add_eval_command(app);
  cli::add_run_command(app);
  cli::add_config_command(app);
  cli::add_bench_command(app);
  cli::add_scene_command(app);
  cli::add_calibrate_command(app);
  app.parse_complete_callback([&] { spdlog::set_level(verbose ? spdlog::level::debug : spdlog::level::info); });
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return cli::exit_usage;
  } catch (const cli::ExitStatus& e) {
    return e.code;
  } catch (const io::InputLost& e) {  // a camera or stream that dropped, a truncated video
    spdlog::error("{}", e.what());
    return cli::exit_input_lost;
  } catch (const Error& e) {
    spdlog::error("{}", e.what());
    return exit_code_for(e.kind());
  } catch (const std::bad_alloc&) {  // past the CPU backend's memory guard: a host copy, a decoder
    spdlog::error("out of memory: an allocation failed (std::bad_alloc); the input needs more memory than this process may "
                  "use (the machine's memory, or ulimit -v)");
    return cli::exit_failure;
  } catch (const std::exception& e) {
    spdlog::error("unexpected failure: {}", e.what());
    return cli::exit_failure;
  }
  return cli::exit_ok;
}

}  // namespace

int main(int argc, char** argv) { return check_standard_output(run_command(argc, argv)); }
