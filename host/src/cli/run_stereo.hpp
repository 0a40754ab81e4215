// The stereo source of `aquavis run`: a second input paired frame by frame with the main one (--right),
// or frames that hold both images side by side (--side-by-side); rectified through a rig (--rig), or
// taken as rectified with Q built from --focal and --baseline (docs/pipeline.md, "Stereo source: range
// and altitude").
#pragma once
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>
#include "aquavis/device.hpp"
#include "aquavis/io.hpp"
#include "aquavis/rectifier.hpp"
#include "aquavis/stereo_rig.hpp"

namespace aquavis::cli {

struct StereoOptions {
  std::string right;          // --right: the right camera's input (any kind run accepts)
  bool side_by_side = false;  // --side-by-side: left half left, right half right
  std::string rig_file;       // --rig
  double focal = 0, baseline = 0;  // --focal (px), --baseline (the rig's units): already rectified pairs

  void add_to(CLI::App& cmd);
  bool enabled() const { return !right.empty() || side_by_side; }
  // Throws Error(invalid_argument) for options that do not make one stereo source with its geometry:
  // --right with --side-by-side, a geometry without a source or a source without one, --rig with
  // --focal/--baseline, one of --focal and --baseline alone, a stereo source on the synthetic scene.
  void check(bool has_input) const;
  // "side-by-side frames of INPUT" / "right camera RIGHT", then ", rectified by RIG" / ", f 700 px, baseline 0.12"
  std::string describe(const std::string& input) const;
};

// Q of a rectified horizontal rig with the principal point at the image centre, as cv::stereoRectify
// gives it (CALIB_ZERO_DISPARITY, the right camera at x = +baseline):
//   [1 0 0 -cx; 0 1 0 -cy; 0 0 0 f; 0 0 1/B 0],  cx = (width - 1) / 2, cy = (height - 1) / 2,
// so that W = d / B and Z = f B / d. Throws Error(invalid_argument) unless focal and baseline are
// finite and positive and the size is not empty.
std::array<double, 16> horizontal_rig_q(double focal_px, double baseline, int width, int height);

// Frames of the left camera, each with its right image. A pair is taken in step: when one side's file
// cannot be decoded the other side's frame is read too, so the pair is skipped as one slot and the next
// pair stays aligned.
class StereoPairSource final : public io::FrameSource {
 public:
  // `right` null: side by side, both images from `main`'s frames.
  StereoPairSource(std::unique_ptr<io::FrameSource> main, std::unique_ptr<io::FrameSource> right, std::string right_name);
  io::MediaKind kind() const override { return main_->kind(); }
  std::optional<int> frame_count() const override;
  double fps() const override { return main_->fps(); }
  // The left frame; right_image() is its right one. Throws Error(invalid_argument) for a pair whose
  // images differ in size, or a side-by-side frame of odd width.
  std::optional<io::Frame> next() override;
  io::TimeBase time_base() const override { return main_->time_base(); }
  int reconnects() const override { return main_->reconnects() + (right_ ? right_->reconnects() : 0); }

  const HostImage& right_image() const { return right_image_; }

 private:
  std::unique_ptr<io::FrameSource> main_, right_;
  std::string right_name_;
  HostImage right_image_;
  int pairs_ = 0;
};

// The two halves of a side-by-side frame. Throws Error(invalid_argument) for an odd width.
std::pair<HostImage, HostImage> split_side_by_side(const HostImage& frame, int frame_number);

// A rectified pair and its reprojection matrix, from the options' geometry.
class StereoGeometry {
 public:
  // Reads the rig (Error(io) for a missing file, Error(invalid_argument) for a bad one): before any
  // output is opened, so a bad rig leaves the files of an earlier run as they were.
  explicit StereoGeometry(const StereoOptions& options);
  ~StereoGeometry();
  bool rectifies() const { return rig_.has_value(); }
  // The pair rectified through the rig on `device` (which must outlive this; only when rectifies():
  // without a rig the pairs are used as they are).
  std::pair<HostImage, HostImage> rectify(Device& device, ConstImageView left, ConstImageView right);
  // Forgets what was made on the device (the rectifier), before that device is closed and reopened.
  void release_device() { rectifier_.reset(); }
  // Q for pairs of width x height: the rig's, or horizontal_rig_q.
  std::array<double, 16> q(int width, int height) const;

 private:
  StereoOptions options_;
  std::optional<StereoRig> rig_;
  std::unique_ptr<Rectifier> rectifier_;
};

}  // namespace aquavis::cli
