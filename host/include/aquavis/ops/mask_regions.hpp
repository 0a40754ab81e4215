// The mask-regions family: post-processing of a foreground mask on the device -- mask &= roi (when
// given), the 3x3 morphology passes of RegionParams (the result replaces the mask), 8-connected
// labelling and per-region area, bounding box and centroid; with RegionParams::mask_min_area, one more
// pass on the device clears the 255 pixels of the regions smaller than min_area from the mask (the region
// list is the same either way). Only the region records come back, not the labels. Checks live in
// host/src/ops/mask_regions.cpp.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "aquavis/op_table.hpp"
#include "aquavis/reference/regions.hpp"
#include "aquavis/region_params.hpp"

namespace aquavis {

// The regions one MaskRegions::enqueue found, as reference::connected_regions gives them.
struct RegionList {
  std::vector<reference::Region> regions;  // area >= min_area, canonical labels, sorted by label
  // 255 pixels after morphology, dropped regions included: counted before the mask_min_area filter (the
  // detector's global-change guard reads it), so it does not depend on mask_min_area.
  std::int64_t foreground_pixels = 0;
};

class MaskRegions {
 public:
  struct Spec {
    RegionParams params;
    ImageDesc mask;
  };
  static constexpr const char* family = "mask regions";
  static void check(const Spec& spec);  // valid params, a non-empty one-channel 8-bit mask

  virtual ~MaskRegions() = default;
  // `mask` and `roi` (255 inside, 0 outside) are mask_desc() images; `roi` may be null.
  void enqueue(Stream& stream, DeviceImage& mask, const DeviceImage* roi);
  // After stream.wait(): the regions of the last enqueue. When they outnumbered the records the download
  // held, this records a larger download on `stream` and waits for it.
  virtual RegionList collect(Stream& stream) = 0;
  const ImageDesc& mask_desc() const { return mask_; }
  const RegionParams& params() const { return params_; }

 protected:
  explicit MaskRegions(const Spec& spec) : params_(spec.params), mask_(spec.mask) {}
  virtual void record(Stream& stream, DeviceImage& mask, const DeviceImage* roi) = 0;

 private:
  RegionParams params_;
  ImageDesc mask_;
};

inline std::unique_ptr<MaskRegions> make_mask_regions(Device& device, const RegionParams& params, const ImageDesc& mask) {
  return make_op<MaskRegions>(device, {params, mask});
}

}  // namespace aquavis
