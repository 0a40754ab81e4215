#include "aquavis/stereo_depth.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "aquavis/error.hpp"
#include "aquavis/ops/stereo_matcher.hpp"
#include "aquavis/param_ranges.hpp"
#include "aquavis/reference/msrcr_pixel.hpp"
#include "stereo_constants.h"

namespace aquavis {
namespace {

// Copies `image` (grey or B,G,R u8) as grey into `out` (sized already), columns [x0, x0 + out width) and
// rows [y0, y0 + out height).
void grey_crop(ConstImageView image, int x0, int y0, HostImage& out) {
  const int w = out.desc.width, h = out.desc.height, c = image.desc.channels;
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* src = image.row(y0 + y) + std::size_t(x0) * std::size_t(c);
    std::uint8_t* dst = out.view().row(y);
    if (c == 1) {
      std::memcpy(dst, src, std::size_t(w));
      continue;
    }
    for (int x = 0; x < w; ++x) dst[x] = reference::gray_of_bgr(src[3 * x], src[3 * x + 1], src[3 * x + 2]);
  }
}

void check_input(ConstImageView v, int width, int height, const char* what) {
  check_view(v, what);
  if (v.desc.format != PixelFormat::u8 || (v.desc.channels != 1 && v.desc.channels != 3) || v.desc.width != width ||
      v.desc.height != height)
    throw Error(ErrorKind::invalid_argument, std::string("stereo: ") + what + " must be " + std::to_string(width) + "x" +
                                                 std::to_string(height) + " grey or BGR u8, got " + to_string(v.desc));
}

}  // namespace

void validate(const reference::SgmParams& p) {
  const struct {
    int value;
    const char* key;
  } fields[] = {{p.min_disparity, "stereo.min_disparity"}, {p.num_disparities, "stereo.num_disparities"},
                {p.paths, "stereo.paths"},                 {p.p1, "stereo.p1"},
                {p.p2, "stereo.p2"},                       {p.p2_gradient, "stereo.p2_gradient"},
                {p.outside_cost, "stereo.outside_cost"},   {p.uniqueness, "stereo.uniqueness"},
                {p.lr_max_diff, "stereo.lr_max_diff"},     {p.speckle_size, "stereo.speckle_size"},
                {p.speckle_range, "stereo.speckle_range"}};
  for (const auto& f : fields) check_param_range("stereo", double(f.value), f.key, std::string(f.key).substr(7));
  reference::check_sgm_params(p);  // the rules between fields: paths 4 or 8, p1 <= p2
}

StereoDepth::StereoDepth(Device& device, int width, int height, const reference::SgmParams& params, std::optional<Box> roi)
    : device_(device), width_(width), height_(height), params_(params) {
  validate(params);
  if (width < 1 || height < 1)
    throw Error(ErrorKind::invalid_argument, "stereo: empty image size " + std::to_string(width) + "x" + std::to_string(height));
  x1_ = width, y1_ = height;
  if (roi) {
    x0_ = std::clamp(int(std::floor(roi->x)), 0, width), y0_ = std::clamp(int(std::floor(roi->y)), 0, height);
    x1_ = std::clamp(int(std::ceil(roi->x + roi->w)), 0, width), y1_ = std::clamp(int(std::ceil(roi->y + roi->h)), 0, height);
    if (x1_ <= x0_ || y1_ <= y0_)
      throw Error(ErrorKind::invalid_argument, "stereo: the region of interest " + std::to_string(roi->x) + "," + std::to_string(roi->y) +
                                                   "," + std::to_string(roi->w) + "," + std::to_string(roi->h) + " leaves no pixel of a " +
                                                   std::to_string(width) + "x" + std::to_string(height) + " image");
  }
  match_x0_ = std::max(0, x0_ - (params.min_disparity + params.num_disparities - 1));
  const int mw = x1_ - match_x0_, mh = y1_ - y0_;
  matcher_ = make_stereo_matcher(device, mw, mh, params);
  stream_ = device.create_stream();
  left_ = device.create_image(matcher_->input_desc());
  right_ = device.create_image(matcher_->input_desc());
  out_ = device.create_image(matcher_->output_desc());
  grey_[0] = HostImage(matcher_->input_desc());
  grey_[1] = HostImage(matcher_->input_desc());
  matched_ = HostImage(matcher_->output_desc());
}

StereoDepth::~StereoDepth() = default;

HostImage StereoDepth::disparity(ConstImageView left, ConstImageView right) {
  check_input(left, width_, height_, "left image");
  check_input(right, width_, height_, "right image");
  grey_crop(left, match_x0_, y0_, grey_[0]);
  grey_crop(right, match_x0_, y0_, grey_[1]);
  device_.upload(*stream_, grey_[0].view(), *left_);
  device_.upload(*stream_, grey_[1].view(), *right_);
  matcher_->enqueue(*stream_, *left_, *right_, *out_);
  device_.download(*stream_, *out_, matched_.view());
  stream_->finish();
  HostImage map(reference::disparity_desc(width_, height_));
  auto* all = reinterpret_cast<std::int16_t*>(map.bytes.data());
  std::fill(all, all + map.desc.pixels(), std::int16_t(AQV_STEREO_INVALID));
  const int skip = x0_ - match_x0_;
  for (int y = y0_; y < y1_; ++y)
    std::memcpy(map.view().row(y) + std::size_t(x0_) * 2, matched_.view().row(y - y0_) + std::size_t(skip) * 2,
                std::size_t(x1_ - x0_) * 2);
  reference::filter_speckles(map.view(), params_.speckle_size, params_.speckle_range);
  return map;
}

}  // namespace aquavis
