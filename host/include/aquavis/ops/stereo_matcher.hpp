// The stereo-matcher family: dense disparity by semi-global matching on a rectified grey pair,
// reference::census_transform .. reference::select_disparities (reference/include/aquavis/reference/
// stereo_sgm.hpp) -- everything but the speckle filter, which StereoDepth runs on the host for every
// backend (host/include/aquavis/stereo_depth.hpp). Integer arithmetic: every backend's output is the
// reference's, bit for bit. Checks live in host/src/ops/stereo_matcher.cpp.
#pragma once
#include <memory>

#include "aquavis/op_table.hpp"
#include "aquavis/reference/stereo_sgm.hpp"

namespace aquavis {

class StereoMatcher {
 public:
  struct Spec {
    int width = 0, height = 0;   // both images, grey u8
    reference::SgmParams params;  // speckle_size / speckle_range are not the op's
  };
  static constexpr const char* family = "stereo-matcher";
  static void check(const Spec& spec);

  virtual ~StereoMatcher() = default;
  // left, right: width x height x 1 u8; disparity: reference::disparity_desc(width, height).
  void enqueue(Stream& stream, const DeviceImage& left, const DeviceImage& right, DeviceImage& disparity);
  const ImageDesc& input_desc() const { return input_; }
  const ImageDesc& output_desc() const { return output_; }
  const reference::SgmParams& params() const { return params_; }

 protected:
  explicit StereoMatcher(const Spec& spec);
  virtual void record(Stream& stream, const DeviceImage& left, const DeviceImage& right, DeviceImage& disparity) = 0;

 private:
  ImageDesc input_, output_;
  reference::SgmParams params_;
};

inline std::unique_ptr<StereoMatcher> make_stereo_matcher(Device& device, int width, int height,
                                                          const reference::SgmParams& params) {
  return make_op<StereoMatcher>(device, {width, height, params});
}

}  // namespace aquavis
