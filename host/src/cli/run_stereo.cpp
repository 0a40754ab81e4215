#include "run_stereo.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "aquavis/error.hpp"

namespace aquavis::cli {

void StereoOptions::add_to(CLI::App& cmd) {
  cmd.add_option("--right", right,
                 "stereo source: the right camera's input (file, folder, video, camera, stream), paired frame by frame with INPUT, "
                 "the left camera");
  cmd.add_flag("--side-by-side", side_by_side, "stereo source: each INPUT frame holds the left image in its left half, the right in its right half");
  cmd.add_option("--rig", rig_file, "stereo source: a rig file (aquavis calibrate stereo, or OpenCV's YAML/XML): rectify each pair, Q from it");
  cmd.add_option("--focal", focal, "stereo source without a rig, pairs already rectified: focal length in pixels")->check(CLI::PositiveNumber);
  cmd.add_option("--baseline", baseline, "stereo source without a rig: the baseline (its unit is the ranges' unit, e.g. m)")
      ->check(CLI::PositiveNumber);
}

void StereoOptions::check(bool has_input) const {
  const bool focal_given = focal > 0, baseline_given = baseline > 0;
  if (!right.empty() && side_by_side)
    throw Error(ErrorKind::invalid_argument, "--right and --side-by-side are two stereo sources: give one");
  if (!enabled()) {
    if (!rig_file.empty() || focal_given || baseline_given)
      throw Error(ErrorKind::invalid_argument, std::string(!rig_file.empty() ? "--rig" : focal_given ? "--focal" : "--baseline") +
                                                   " is for a stereo source: give --right RIGHT or --side-by-side");
    return;
  }
  if (!has_input)
    throw Error(ErrorKind::invalid_argument, "a stereo source needs INPUT (the left camera, or the side-by-side frames): "
                                             "the synthetic scene has one camera");
  if (!rig_file.empty() && (focal_given || baseline_given))
    throw Error(ErrorKind::invalid_argument, "--rig gives the focal length and baseline: leave out --focal and --baseline");
  if (rig_file.empty() && !(focal_given && baseline_given)) {
    if (focal_given || baseline_given)
      throw Error(ErrorKind::invalid_argument, std::string(focal_given ? "--focal" : "--baseline") + " needs " +
                                                   (focal_given ? "--baseline M" : "--focal PX") + " too");
    throw Error(ErrorKind::invalid_argument, "a stereo source (--right or --side-by-side) needs its geometry: --rig RIG.yaml, or "
                                             "--focal PX and --baseline M for pairs that are already rectified");
  }
}

std::string StereoOptions::describe(const std::string& input) const {
  std::string out = side_by_side ? "side-by-side frames of " + input : "left " + input + ", right " + right;
  if (!rig_file.empty()) return out + ", rectified by " + rig_file;
  return out + fmt::format(", rectified, f {:g} px, baseline {:g}", focal, baseline);
}

std::array<double, 16> horizontal_rig_q(double focal_px, double baseline, int width, int height) {
  if (!(std::isfinite(focal_px) && focal_px > 0 && std::isfinite(baseline) && baseline > 0))
    throw Error(ErrorKind::invalid_argument, "stereo: the focal length and the baseline must be finite and > 0");
  if (width < 1 || height < 1) throw Error(ErrorKind::invalid_argument, "stereo: empty frame");
  const double cx = (width - 1) / 2.0, cy = (height - 1) / 2.0;
  return {1, 0, 0, -cx,  //
          0, 1, 0, -cy,  //
          0, 0, 0, focal_px,
          0, 0, 1 / baseline, 0};
}

StereoPairSource::StereoPairSource(std::unique_ptr<io::FrameSource> main, std::unique_ptr<io::FrameSource> right, std::string right_name)
    : main_(std::move(main)), right_(std::move(right)), right_name_(std::move(right_name)) {}

std::optional<int> StereoPairSource::frame_count() const {
  const auto l = main_->frame_count();
  if (!right_) return l;
  const auto r = right_->frame_count();
  return l && r ? std::optional<int>(std::min(*l, *r)) : std::nullopt;
}

std::pair<HostImage, HostImage> split_side_by_side(const HostImage& frame, int frame_number) {
  const ImageDesc& d = frame.desc;
  if (d.width % 2 != 0)
    throw Error(ErrorKind::invalid_argument, fmt::format("--side-by-side: frame {} is {}: an odd width does not split into two equal halves",
                                                         frame_number, to_string(d)));
  ImageDesc half = d;
  half.width = d.width / 2;
  HostImage left(half), right(half);
  const std::size_t row = half.row_bytes();
  const ConstImageView src = frame.view();
  for (int y = 0; y < d.height; ++y) {
    std::memcpy(left.bytes.data() + std::size_t(y) * row, src.row(y), row);
    std::memcpy(right.bytes.data() + std::size_t(y) * row, src.row(y) + row, row);
  }
  return {std::move(left), std::move(right)};
}

std::optional<io::Frame> StereoPairSource::next() {
  if (!right_) {
    std::optional<io::Frame> frame = main_->next();
    if (!frame) return frame;
    ++pairs_;
    auto [left, right] = split_side_by_side(frame->image, pairs_);
    frame->image = std::move(left);
    right_image_ = std::move(right);
    return frame;
  }
  // Both sides advance on every call, also when one side's file is corrupt (Error(io), which the frame
  // loop skips): the next pair is then still a pair. A lost input (InputLost) ends the run either way.
  std::exception_ptr corrupt;
  std::optional<io::Frame> left, right;
  try {
    left = main_->next();
  } catch (const io::InputLost&) {
    throw;
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::io) throw;
    corrupt = std::current_exception();
  }
  if (!left && !corrupt) return std::nullopt;
  try {
    right = right_->next();
  } catch (const io::InputLost&) {
    throw;
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::io) throw;
    if (!corrupt) corrupt = std::make_exception_ptr(Error(ErrorKind::io, right_name_ + ": " + e.what()));
  }
  ++pairs_;
  if (corrupt) std::rethrow_exception(corrupt);
  if (!right) {
    spdlog::warn("stereo: the right input {} ended at pair {}, before the left one: the run stops there", right_name_, pairs_);
    return std::nullopt;
  }
  if (!(left->image.desc == right->image.desc))
    throw Error(ErrorKind::invalid_argument, fmt::format("stereo: pair {}: the left frame is {} but the right ({}) is {}", pairs_,
                                                         to_string(left->image.desc), right_name_, to_string(right->image.desc)));
  right_image_ = std::move(right->image);
  return left;
}

StereoGeometry::StereoGeometry(const StereoOptions& options) : options_(options) {
  if (options_.rig_file.empty()) return;
  rig_ = read_rig(options_.rig_file);
  spdlog::info("stereo: rectifying with {} (f {:.1f} px, baseline {:.4g})", options_.rig_file, rectified_focal(*rig_),
               rectified_baseline(*rig_));
}

StereoGeometry::~StereoGeometry() = default;

std::pair<HostImage, HostImage> StereoGeometry::rectify(Device& device, ConstImageView left, ConstImageView right) {
  if (!rig_) throw Error(ErrorKind::invalid_argument, "stereo: no rig to rectify with");
  if (!rectifier_) rectifier_ = std::make_unique<Rectifier>(device, *rig_);
  return rectifier_->rectify(left, right);
}

std::array<double, 16> StereoGeometry::q(int width, int height) const {
  if (rig_) return rig_->q;
  return horizontal_rig_q(options_.focal, options_.baseline, width, height);
}

}  // namespace aquavis::cli
