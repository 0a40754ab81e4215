// aquavis calibrate stereo LEFT RIGHT --board 9x6 --square 0.025 -o rig.yaml: stereo calibration from
// chessboard pairs (aquavis::calibrate_stereo, the procedure of OpenCV's stereo_calib sample), written as
// a rig file. LEFT and RIGHT are folders of images, or a folder and a file-name pattern (DIR/left*.jpg)
// when both cameras' images share a folder; pairs are the i-th image of each, sorted by file name.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <fmt/format.h>

#include "aquavis/error.hpp"
#include "aquavis/io.hpp"
#include "aquavis/stereo_calibration.hpp"
#include "cli_common.hpp"

namespace aquavis::cli {

namespace {

namespace fs = std::filesystem;

struct CalibrateOptions {
  std::string left, right, board = "9x6", out;
  double square = 0.025;
  double alpha = 0;
  int min_pairs = 3;
};

// '*' any run of characters, '?' one character.
bool wildcard_match(const std::string& pattern, const std::string& name) {
  std::size_t p = 0, n = 0, star = std::string::npos, resume = 0;
  while (n < name.size()) {
    if (p < pattern.size() && (pattern[p] == '?' || pattern[p] == name[n])) {
      ++p;
      ++n;
    } else if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      resume = n;
    } else if (star != std::string::npos) {
      p = star + 1;
      n = ++resume;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

// The images a LEFT / RIGHT argument names, sorted by file name.
std::vector<std::string> list_images(const std::string& arg, const char* side) {
  fs::path folder(arg);
  std::string pattern = "*";
  const std::string name = folder.filename().string();
  if (name.find_first_of("*?") != std::string::npos) {
    pattern = name;
    folder = folder.parent_path().empty() ? fs::path(".") : folder.parent_path();
  }
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw Error(ErrorKind::io, fmt::format("{} {}: no such folder", side, folder.string()));
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(folder, ec))
    if (entry.is_regular_file() && io::is_image_file(entry.path()) && wildcard_match(pattern, entry.path().filename().string()))
      files.push_back(entry.path().string());
  if (ec) throw Error(ErrorKind::io, fmt::format("{} {}: cannot list the folder: {}", side, folder.string(), ec.message()));
  std::sort(files.begin(), files.end());
  if (files.empty()) throw Error(ErrorKind::io, fmt::format("{} {}: no images", side, arg));
  return files;
}

void calibrate(const CalibrateOptions& o) {
  StereoCalibrationOptions options;
  options.board = parse_board(o.board, o.square);  // a bad board is exit 2 before any image is read
  options.alpha = o.alpha;
  options.min_pairs = o.min_pairs;
  check_output_folder(o.out, "-o");
  const std::vector<std::string> left = list_images(o.left, "LEFT"), right = list_images(o.right, "RIGHT");
  if (left == right)
    throw Error(ErrorKind::invalid_argument, "LEFT and RIGHT name the same images; when both cameras' images share a folder, "
                                             "give patterns such as DIR/left*.jpg DIR/right*.jpg");
  if (left.size() != right.size())
    throw Error(ErrorKind::invalid_argument, fmt::format("LEFT has {} images and RIGHT {}: pairs need the same count "
                                                         "(the i-th of each, sorted by file name)",
                                                         left.size(), right.size()));
  const StereoCalibration result = calibrate_stereo(left, right, options);
  for (const CalibrationPair& p : result.pairs)
    if (!p.used) spdlog::warn("skipped {} + {}: {}", fs::path(p.left).filename().string(), fs::path(p.right).filename().string(), p.skipped);
  write_rig(o.out, result.rig);
  const StereoRig& rig = result.rig;
  fmt::print("pairs: {} used, {} skipped of {}\n", result.used, result.pairs.size() - std::size_t(result.used), result.pairs.size());
  fmt::print("reprojection RMS: {:.4f} px\n", rig.rms);
  fmt::print("average epipolar error: {:.4f} px\n", result.epipolar_error);
  fmt::print("image size: {}x{}, rectified focal length {:.2f} px, baseline {:.5g} (units of --square)\n", rig.width, rig.height,
             rectified_focal(rig), rectified_baseline(rig));
  fmt::print("wrote {}\n", o.out);
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("calibrate", "calibrate cameras from chessboard images");
  cmd->require_subcommand(1);
  auto options = std::make_shared<CalibrateOptions>();
  auto* stereo = cmd->add_subcommand("stereo", "stereo calibration and rectification from chessboard pairs -> a rig file");
  stereo->add_option("LEFT", options->left, "left camera's images: a folder, or DIR/PATTERN (e.g. 'data/left*.jpg')")->required();
  stereo->add_option("RIGHT", options->right, "right camera's images, paired with LEFT's by sorted file name")->required();
  stereo->add_option("--board", options->board, "inner corners, COLUMNSxROWS")->capture_default_str();
  stereo->add_option("--square", options->square, "the side of a square (metres: T and depths come in this unit)")->capture_default_str();
  stereo->add_option("--alpha", options->alpha, "stereoRectify's free scaling: 0 only valid pixels, 1 all source pixels, -1 OpenCV's default")
      ->check(CLI::Range(-1.0, 1.0))
      ->capture_default_str();
  stereo->add_option("--min-pairs", options->min_pairs, "fewest pairs with the board found in both images")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  stereo->add_option("-o,--output", options->out, "rig file to write (.yaml, .yml, .xml or .json)")->required();
  stereo->callback([options] { calibrate(*options); });
}

}  // namespace aquavis::cli
