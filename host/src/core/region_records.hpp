// The region records that the Vulkan and OpenCL region kernels download (kernels/common/region_constants.h),
// turned into the reference's regions: sorted by root (the raster index of the first pixel), numbered
// 1, 2, ... in that order, so the labels are those of reference::connected_regions.
#pragma once
#include <cstddef>
#include <cstdint>

#include "aquavis/ops/mask_regions.hpp"

namespace aquavis {

// `records` holds `count` records of AQV_REGION_RECORD_WORDS words, in any order.
RegionList regions_from_records(const std::uint32_t* records, std::size_t count, std::int64_t foreground_pixels);

}  // namespace aquavis
