// Stereo rectification on a device (aquavis/rectifier.hpp). The maps are OpenCV's own fixed-point maps
// (CV_16SC2 + CV_16UC1), so the Remap kernels reproduce cv::remap(INTER_LINEAR, BORDER_CONSTANT 0) on them.
#include "aquavis/rectifier.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <cstring>
#include <string>

#include "aquavis/error.hpp"

namespace aquavis {
namespace {

reference::RemapMaps camera_maps(const std::array<double, 9>& k, const std::vector<double>& d, const std::array<double, 9>& r,
                                 const std::array<double, 12>& p, cv::Size size) {
  const cv::Mat km(3, 3, CV_64F, const_cast<double*>(k.data()));
  const cv::Mat rm(3, 3, CV_64F, const_cast<double*>(r.data()));
  const cv::Mat pm(3, 4, CV_64F, const_cast<double*>(p.data()));
  cv::Mat xy, frac;
  cv::initUndistortRectifyMap(km, cv::Mat(d, true), rm, pm, size, CV_16SC2, xy, frac);
  reference::RemapMaps maps;
  maps.width = size.width;
  maps.height = size.height;
  maps.xy.resize(std::size_t(size.area()) * 2);
  maps.frac.resize(std::size_t(size.area()));
  for (int y = 0; y < size.height; ++y) {
    std::memcpy(maps.xy.data() + std::size_t(y) * std::size_t(size.width) * 2, xy.ptr<std::int16_t>(y),
                std::size_t(size.width) * 2 * sizeof(std::int16_t));
    std::memcpy(maps.frac.data() + std::size_t(y) * std::size_t(size.width), frac.ptr<std::uint16_t>(y),
                std::size_t(size.width) * sizeof(std::uint16_t));
  }
  return maps;
}

}  // namespace

std::pair<reference::RemapMaps, reference::RemapMaps> rectification_maps(const StereoRig& rig, int width, int height) {
  if (width < 1 || height < 1 || width > 32767 || height > 32767)
    throw Error(ErrorKind::invalid_argument, "rectification maps of " + std::to_string(width) + "x" + std::to_string(height) +
                                                 ": the size must be 1 to 32767 (16-bit map coordinates)");
  const cv::Size size(width, height);
  return {camera_maps(rig.k1, rig.d1, rig.r1, rig.p1, size), camera_maps(rig.k2, rig.d2, rig.r2, rig.p2, size)};
}

Rectifier::Rectifier(Device& device, const StereoRig& rig, RectifierOptions options)
    : device_(device), rig_(rig), options_(options) {
  if (rig_.width > 0 && rig_.height > 0) maps_ = rectification_maps(rig_, rig_.width, rig_.height);
}

Rectifier::~Rectifier() = default;

void Rectifier::plan(const ImageDesc& input) {
  if (rig_.width > 0 && (input.width != rig_.width || input.height != rig_.height))
    throw Error(ErrorKind::invalid_argument, "rectification: the images are " + std::to_string(input.width) + "x" +
                                                 std::to_string(input.height) + ", the rig was calibrated at " +
                                                 std::to_string(rig_.width) + "x" + std::to_string(rig_.height));
  if (!maps_) maps_ = rectification_maps(rig_, input.width, input.height);
  ImageDesc colour = input;
  if (options_.bayer) {
    debayer_ = make_debayer(device_, input, *options_.bayer);
    colour = debayer_->output_desc();
  } else {
    debayer_.reset();
  }
  remap_[0] = make_remap(device_, colour, maps_->first);
  remap_[1] = make_remap(device_, colour, maps_->second);
  if (!stream_) stream_ = device_.create_stream();
  for (int k = 0; k < 2; ++k) {
    raw_[k] = device_.create_image(input);
    colour_[k] = options_.bayer ? device_.create_image(colour) : nullptr;
    out_[k] = device_.create_image(remap_[k]->output_desc());
  }
  planned_ = input;
}

std::pair<HostImage, HostImage> Rectifier::rectify(ConstImageView left, ConstImageView right) {
  check_view(left, "rectification left image");
  check_view(right, "rectification right image");
  if (!(left.desc == right.desc))
    throw Error(ErrorKind::invalid_argument, "rectification: the left image is " + to_string(left.desc) + ", the right " + to_string(right.desc));
  if (!(left.desc == planned_) || !remap_[0]) plan(left.desc);
  HostImage out[2] = {HostImage(remap_[0]->output_desc()), HostImage(remap_[1]->output_desc())};
  const ConstImageView in[2] = {left, right};
  for (int k = 0; k < 2; ++k) {
    device_.upload(*stream_, in[k], *raw_[k]);
    if (debayer_) debayer_->enqueue(*stream_, *raw_[k], *colour_[k]);
    remap_[k]->enqueue(*stream_, debayer_ ? *colour_[k] : *raw_[k], *out_[k]);
    device_.download(*stream_, *out_[k], out[k].view());
  }
  stream_->finish();
  return {std::move(out[0]), std::move(out[1])};
}

}  // namespace aquavis
