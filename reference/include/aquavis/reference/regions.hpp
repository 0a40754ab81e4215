// Connected regions of a mask (8-connectivity): the reference of the region kernels. Labels are
// canonical: regions are numbered 1, 2, ... in the raster order of their first pixel, so any two
// implementations that find the same regions give the same labels.
#pragma once
#include <cstdint>
#include <vector>

#include "aquavis/box.hpp"
#include "aquavis/image.hpp"

namespace aquavis::reference {

struct Region {
  int label = 0;
  std::int64_t area = 0;  // pixels
  Box box;                // tight bounding box, pixel units (x, y of the top-left pixel; w, h in pixels)
  double cx = 0, cy = 0;  // centroid: the mean pixel index (x, y)
};

// Regions of the pixels equal to 255 with at least `min_area` pixels, sorted by label. When `labels` is
// given it receives the canonical label of every pixel (0 = background or dropped), row-major.
std::vector<Region> connected_regions(ConstImageView mask, std::int64_t min_area = 1, std::vector<int>* labels = nullptr);

// RegionParams::mask_min_area: every 255 pixel of a region (8-connected, as connected_regions finds
// them) with fewer than `min_area` pixels becomes 0, in place; the other pixels (0, and values such as
// a shadow label 127, which are no region's) are left as they are. Returns the pixels it cleared.
std::int64_t drop_small_regions(ImageView mask, std::int64_t min_area);

// The target: the largest region (ties: the lowest label); null when there is none.
const Region* largest_region(const std::vector<Region>& regions);

}  // namespace aquavis::reference
