// Mask post-processing and downscaling on the CPU backend, on host views: the reference's functions
// (morphology, connected regions, area downscaling), which are the specification the kernels follow.
#pragma once
#include <cstdint>
#include <vector>

#include "aquavis/ops/mask_regions.hpp"

namespace aquavis::cpu {

class MaskRegionsRunner {
 public:
  MaskRegionsRunner(const RegionParams& params, const ImageDesc& mask);
  // mask &= roi (when given), the morphology passes in place, then the regions (and with mask_min_area,
  // the dropped regions cleared from the mask).
  void run(ImageView mask, const ConstImageView* roi);
  const RegionList& last() const { return last_; }
  const ImageDesc& mask_desc() const { return desc_; }

 private:
  RegionParams params_;
  ImageDesc desc_;
  RegionList last_;
  std::vector<std::uint8_t> work_[3];  // the mask, the next pass's result, the row pass's scratch
  std::vector<int> labels_;            // mask_min_area: the canonical labels (0 = background or dropped)
};

}  // namespace aquavis::cpu
