// aquavis stereo LEFT RIGHT --disparity OUT: dense disparity of one rectified pair (two image files) or
// of many (two folders, videos or cameras, paired frame by frame), written as 16-bit PNGs holding
// disparity x 16 (0 = no disparity), and optionally as point clouds (PLY) through a rig's Q.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <tuple>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "aquavis/error.hpp"
#include "aquavis/io.hpp"
#include "aquavis/point_cloud.hpp"
#include "aquavis/rectifier.hpp"
#include "aquavis/stereo_rig.hpp"
#include "aquavis/stereo_depth.hpp"
#include "cli_common.hpp"
#include "key_options.hpp"
#include "stereo_constants.h"
#include "stop_signals.hpp"

namespace fs = std::filesystem;

namespace aquavis::cli {
namespace {

// Disparity x 16 as a 16-bit PNG, 0 where there is none (a valid 0 reads as none too: a point at
// infinity), through a temporary file and a rename.
void write_disparity_png(const fs::path& path, const HostImage& disparity) {
  cv::Mat png(disparity.desc.height, disparity.desc.width, CV_16U);
  for (int y = 0; y < png.rows; ++y) {
    const auto* src = reinterpret_cast<const std::int16_t*>(disparity.view().row(y));
    auto* dst = png.ptr<std::uint16_t>(y);
    for (int x = 0; x < png.cols; ++x) dst[x] = src[x] > 0 ? std::uint16_t(src[x]) : 0;
  }
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".png", png, bytes)) throw Error(ErrorKind::io, path.string() + ": cannot encode the disparity PNG");
  write_text_file(path.string(), std::string(bytes.begin(), bytes.end()), "--disparity");
}

struct StereoCommand {
  std::string left, right, disparity_out, cloud_out, roi_text, rig_file;
  std::vector<std::string> sets;
  std::optional<int> max_disparity, min_disparity;
  double voxel = 0.05;
  bool quiet = false;
  DeviceOptions device;

  reference::SgmParams params() const {
    PipelineParams p;
    apply_set_options(sets, p);
    if (min_disparity) p.stereo.min_disparity = *min_disparity;
    if (max_disparity) {
      if (*max_disparity < p.stereo.min_disparity)
        throw Error(ErrorKind::invalid_argument, fmt::format("--max-disparity {} is below the smallest disparity {}", *max_disparity,
                                                             p.stereo.min_disparity));
      p.stereo.num_disparities = *max_disparity - p.stereo.min_disparity + 1;
      if (p.stereo.num_disparities > AQV_STEREO_MAX_DISPARITIES)
        throw Error(ErrorKind::invalid_argument, fmt::format("--max-disparity {}: at most {} disparities are searched (from {} to {})",
                                                             *max_disparity, AQV_STEREO_MAX_DISPARITIES, p.stereo.min_disparity,
                                                             p.stereo.min_disparity + AQV_STEREO_MAX_DISPARITIES - 1));
    }
    validate(p.stereo);
    return p.stereo;
  }

  std::optional<Box> roi() const {
    if (roi_text.empty()) return std::nullopt;
    double v[4];
    if (std::sscanf(roi_text.c_str(), "%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3]) != 4 || v[2] <= 0 || v[3] <= 0)
      throw Error(ErrorKind::invalid_argument, "--roi: expected X,Y,W,H with W, H > 0, got '" + roi_text + "'");
    return Box{v[0], v[1], v[2], v[3]};
  }

  void run() const {
    const reference::SgmParams p = params();
    const std::optional<Box> region = roi();
    if (!cloud_out.empty() && rig_file.empty())
      throw Error(ErrorKind::invalid_argument, "--cloud needs the rig's reprojection matrix: give --rig RIG.yaml");
    if (!(voxel >= 0)) throw Error(ErrorKind::invalid_argument, "--voxel must be >= 0 (0: every point)");
    const std::optional<StereoRig> rig = rig_file.empty() ? std::nullopt : std::optional<StereoRig>(read_rig(rig_file));
    const bool single = io::is_image_file(left) && io::is_image_file(right);
    if (!cloud_out.empty()) {
      if (single) {
        check_output_folder(cloud_out, "--cloud");
      } else {
        std::error_code ec;
        fs::create_directories(cloud_out, ec);
        if (ec || !fs::is_directory(cloud_out)) throw Error(ErrorKind::io, "--cloud " + cloud_out + ": cannot make the output folder");
      }
    }
    if (single) {
      check_output_folder(disparity_out, "--disparity");
    } else {
      std::error_code ec;
      fs::create_directories(disparity_out, ec);
      if (ec || !fs::is_directory(disparity_out))
        throw Error(ErrorKind::io, "--disparity " + disparity_out + ": cannot make the output folder for a sequence of pairs");
    }
    if (single && fs::path(disparity_out).extension() != ".png")
      throw Error(ErrorKind::invalid_argument, "--disparity " + disparity_out + ": the disparity is written as a 16-bit PNG; name it .png");
    auto left_source = io::open_source(left), right_source = io::open_source(right);
    auto dev = device.open();
    spdlog::info("stereo: {} disparities from {}, {} paths, P1 {} P2 {}", p.num_disparities, p.min_disparity, p.paths, p.p1, p.p2);
    StopSignals stop;
    std::unique_ptr<StereoDepth> depth;
    std::unique_ptr<Rectifier> rectifier;
    if (rig) {
      rectifier = std::make_unique<Rectifier>(*dev, *rig);
      spdlog::info("stereo: rectifying with {} (f {:.1f} px, baseline {:.4g})", rig_file, rectified_focal(*rig), rectified_baseline(*rig));
    }
    Progress progress(left_source->frame_count(), !quiet);
    int pairs = 0;
    double ms_total = 0, density_total = 0;
    while (stop.received() == 0) {
      auto l = left_source->next();
      auto r = right_source->next();
      if (!l || !r) {
        if (l || r) spdlog::warn("stereo: {} ended first; the pairs stop there", l ? right : left);
        break;
      }
      if (l->image.desc.width != r->image.desc.width || l->image.desc.height != r->image.desc.height)
        throw Error(ErrorKind::invalid_argument, fmt::format("stereo: pair {}: left {} and right {} differ in size", pairs + 1,
                                                             to_string(l->image.desc), to_string(r->image.desc)));
      if (!depth || depth->width() != l->image.desc.width || depth->height() != l->image.desc.height)
        depth = std::make_unique<StereoDepth>(*dev, l->image.desc.width, l->image.desc.height, p, region);
      const auto t0 = std::chrono::steady_clock::now();
      if (rectifier) std::tie(l->image, r->image) = rectifier->rectify(l->image.view(), r->image.view());
      const HostImage map = depth->disparity(l->image.view(), r->image.view());
      ms_total += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      std::size_t valid = 0;
      for (std::size_t i = 0; i < map.desc.pixels(); ++i) valid += reinterpret_cast<const std::int16_t*>(map.bytes.data())[i] >= 0;
      density_total += 100.0 * double(valid) / double(map.desc.pixels());
      const fs::path out = single ? fs::path(disparity_out) : fs::path(disparity_out) / (fs::path(l->name).stem().string() + ".png");
      write_disparity_png(out, map);
      if (!cloud_out.empty()) {
        std::vector<CloudPoint> points = reproject_to_points(map.view(), l->image.view(), rig->q);
        if (voxel > 0) points = voxel_downsample(points, voxel);
        write_ply(single ? fs::path(cloud_out) : fs::path(cloud_out) / (fs::path(l->name).stem().string() + ".ply"), points);
      }
      ++pairs;
      progress.tick();
    }
    progress.done();
    if (pairs == 0) throw Error(ErrorKind::io, "stereo: no pair of frames in " + left + " and " + right);
    if (!quiet)
      spdlog::info("stereo: {} pair{}, mean density {:.1f} %, {:.1f} ms a pair on {}", pairs, pairs == 1 ? "" : "s", density_total / pairs,
                   ms_total / pairs, dev->info().name);
    if (stop.received() != 0) {
      spdlog::warn("stereo: stopped by {} after {} pair{}", StopSignals::name(stop.received()), pairs, pairs == 1 ? "" : "s");
      throw ExitStatus{128 + stop.received()};
    }
  }
};

}  // namespace

void add_stereo_command(CLI::App& app) {
  auto state = std::make_shared<StereoCommand>();
  auto* cmd = app.add_subcommand("stereo", "dense disparity of rectified stereo pairs by semi-global matching (16-bit PNG, disparity x 16)");
  cmd->add_option("LEFT", state->left, "left image, or a folder / video / camera of left frames")->required();
  cmd->add_option("RIGHT", state->right, "right image, or a folder / video / camera of right frames, paired in order")->required();
  cmd->add_option("--disparity", state->disparity_out, "output: a .png for one pair, a folder for many (LEFT_NAME.png each)")->required();
  cmd->add_option("--max-disparity", state->max_disparity, "largest disparity searched, px (sets stereo.num_disparities = this - min + 1)");
  cmd->add_option("--min-disparity", state->min_disparity, "smallest disparity searched, px (stereo.min_disparity)");
  cmd->add_option("--roi", state->roi_text, "X,Y,W,H: match only this region of the left image (outside: no disparity)");
  cmd->add_option("--rig", state->rig_file, "a rig file (aquavis calibrate stereo, or OpenCV's YAML/XML): rectify each pair first");
  cmd->add_option("--cloud", state->cloud_out, "also write the points X, Y, Z, colour (PLY, voxel-reduced): a .ply, or a folder for many pairs; needs --rig");
  cmd->add_option("--voxel", state->voxel, "voxel edge of the cloud's reduction, in the rig's units (0: every point)")->capture_default_str();
  cmd->add_option("--set", state->sets, "KEY=VALUE: a stereo.* configuration key (repeatable)");
  cmd->add_flag("-q,--quiet", state->quiet, "no progress line or summary");
  state->device.add_to(*cmd);
  cmd->callback([state] { state->run(); });
}

}  // namespace aquavis::cli
