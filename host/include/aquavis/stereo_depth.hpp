// Disparity maps of rectified stereo pairs on one device: the grey conversion, the region of interest,
// the stereo-matcher op (aquavis/ops/stereo_matcher.hpp) and the speckle filter, which runs on the host
// after the download for every backend (reference::filter_speckles), so every backend's maps are equal.
#pragma once
#include <memory>
#include <optional>
#include <vector>

#include "aquavis/box.hpp"
#include "aquavis/device.hpp"
#include "aquavis/reference/stereo_sgm.hpp"

namespace aquavis {

class StereoMatcher;

class StereoDepth {
 public:
  // Pairs of width x height. Inside `roi` (clipped to the image; the whole image when absent) every pixel
  // is matched as in a whole-image run: the matched area reaches left of the region by the largest
  // disparity, so that the region's left columns keep their candidates. Outside it the map is invalid.
  // Throws Error(invalid_argument) for bad parameters or a region that leaves no pixel.
  StereoDepth(Device& device, int width, int height, const reference::SgmParams& params, std::optional<Box> roi = {});
  ~StereoDepth();
  StereoDepth(const StereoDepth&) = delete;
  StereoDepth& operator=(const StereoDepth&) = delete;

  // left, right: u8 grey or B,G,R (grey = reference::gray_of_bgr), width x height. Returns disparity x 16
  // (reference::disparity_desc; negative = none).
  HostImage disparity(ConstImageView left, ConstImageView right);

  // Device time of the last disparity()'s steps: its uploads, the matcher's kernels and the download
  // (empty on the CPU backend).
  std::vector<DispatchTiming> last_timings() const { return stream_->timings(); }
  const reference::SgmParams& params() const { return params_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  Device& device_;
  int width_, height_;
  reference::SgmParams params_;
  int x0_ = 0, y0_ = 0, x1_ = 0, y1_ = 0;  // the region, clipped
  int match_x0_ = 0;                      // where the matched area starts (x0_ minus the reach)
  std::unique_ptr<StereoMatcher> matcher_;
  std::unique_ptr<Stream> stream_;
  std::unique_ptr<DeviceImage> left_, right_, out_;
  HostImage grey_[2], matched_;
};

// Throws Error(invalid_argument) "stereo: KEY must be RANGE" (the configuration table's ranges,
// aquavis/param_ranges.hpp) or naming the rule two parameters break (p1 <= p2, paths 4 or 8).
void validate(const reference::SgmParams& params);

}  // namespace aquavis
