#include "region_records.hpp"

#include <algorithm>
#include <vector>

#include "region_constants.h"

namespace aquavis {

RegionList regions_from_records(const std::uint32_t* records, std::size_t count, std::int64_t foreground_pixels) {
  std::vector<const std::uint32_t*> order(count);
  for (std::size_t i = 0; i < count; ++i) order[i] = records + i * AQV_REGION_RECORD_WORDS;
  std::sort(order.begin(), order.end(),
            [](const std::uint32_t* a, const std::uint32_t* b) { return a[AQV_REGION_ROOT] < b[AQV_REGION_ROOT]; });
  auto wide = [](std::uint32_t lo, std::uint32_t hi) { return double((std::uint64_t(hi) << 32) | lo); };
  RegionList list;
  list.foreground_pixels = foreground_pixels;
  list.regions.reserve(count);
  for (const std::uint32_t* r : order) {
    reference::Region region;
    region.label = int(list.regions.size()) + 1;
    region.area = r[AQV_REGION_AREA];
    const double x0 = r[AQV_REGION_X0], y0 = r[AQV_REGION_Y0];
    region.box = {x0, y0, double(r[AQV_REGION_X1]) - x0 + 1.0, double(r[AQV_REGION_Y1]) - y0 + 1.0};
    // The reference sums the coordinates in doubles, exactly (below 2^53), then divides once: the same.
    region.cx = wide(r[AQV_REGION_SUM_X_LO], r[AQV_REGION_SUM_X_HI]) / double(region.area);
    region.cy = wide(r[AQV_REGION_SUM_Y_LO], r[AQV_REGION_SUM_Y_HI]) / double(region.area);
    list.regions.push_back(region);
  }
  return list;
}

}  // namespace aquavis
