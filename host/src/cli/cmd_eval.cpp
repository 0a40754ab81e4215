// aquavis eval: scores of a stage against ground truth (detect: cmd_eval_detect.cpp, track: cmd_eval_track.cpp, stereo: cmd_eval_stereo.cpp).
#include "cli_common.hpp"

namespace aquavis::cli {

void add_eval_command(CLI::App& app) {
  auto* eval = app.add_subcommand("eval", "score a stage against ground truth");
  eval->require_subcommand(1);
  add_eval_detect_command(*eval);
  add_eval_track_command(*eval);
  add_eval_stereo_command(*eval);
}

}  // namespace aquavis::cli
