// Rectification of stereo pairs on a device: both cameras' remap tables are computed once from the rig
// (cv::initUndistortRectifyMap with R1 / P1 and R2 / P2, fixed point as cv::remap takes them), uploaded
// once into two Remap ops, and each pair is uploaded, remapped and downloaded (optionally debayered
// first, for raw Bayer cameras).
#pragma once
#include <memory>
#include <optional>
#include <utility>

#include "aquavis/device.hpp"
#include "aquavis/ops/debayer.hpp"
#include "aquavis/ops/remap.hpp"
#include "aquavis/stereo_rig.hpp"

namespace aquavis {

struct RectifierOptions {
  std::optional<reference::BayerPattern> bayer;  // set: the inputs are one-channel Bayer mosaics, debayered to BGR first
};

// The fixed-point maps of both cameras for width x height images (the rig's size, or the images' when
// the rig does not say): index 0 left, 1 right.
std::pair<reference::RemapMaps, reference::RemapMaps> rectification_maps(const StereoRig& rig, int width, int height);

class Rectifier {
 public:
  // Computes the maps now when the rig knows its image size, else on the first pair. Does not keep `device`
  // beyond its own lifetime: the device must outlive the Rectifier.
  Rectifier(Device& device, const StereoRig& rig, RectifierOptions options = {});
  ~Rectifier();
  Rectifier(const Rectifier&) = delete;
  Rectifier& operator=(const Rectifier&) = delete;

  // The rectified pair, the size of the inputs (which must be the same desc: 8-bit, 1 to 4 channels, or
  // one-channel mosaics with options.bayer; the rig's size when it has one). Throws Error(invalid_argument)
  // for inputs that do not fit.
  std::pair<HostImage, HostImage> rectify(ConstImageView left, ConstImageView right);

  const StereoRig& rig() const { return rig_; }

 private:
  void plan(const ImageDesc& input);
  Device& device_;
  StereoRig rig_;
  RectifierOptions options_;
  std::optional<std::pair<reference::RemapMaps, reference::RemapMaps>> maps_;
  ImageDesc planned_{};
  std::unique_ptr<Stream> stream_;
  std::unique_ptr<Debayer> debayer_;
  std::unique_ptr<Remap> remap_[2];
  std::unique_ptr<DeviceImage> raw_[2], colour_[2], out_[2];
};

}  // namespace aquavis
