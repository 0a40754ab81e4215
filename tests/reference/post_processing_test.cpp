// Morphology and connected regions of the reference, on hand-made masks.
#include <gtest/gtest.h>

#include "aquavis/reference/morphology.hpp"
#include "aquavis/reference/regions.hpp"

using namespace aquavis;
using namespace aquavis::reference;

namespace {

HostImage mask_from(const std::vector<std::string>& rows) {
  HostImage m(ImageDesc{int(rows[0].size()), int(rows.size()), 1, PixelFormat::u8});
  for (std::size_t y = 0; y < rows.size(); ++y)
    for (std::size_t x = 0; x < rows[y].size(); ++x) m.bytes[y * rows[0].size() + x] = rows[y][x] == '#' ? 255 : 0;
  return m;
}

TEST(Regions, EightConnectedRegionsWithCanonicalLabelsAndStatistics) {
  const auto m = mask_from({"##....#",
                            "..#...#",
                            ".......",
                            "#.....#",
                            "##...##"});
  std::vector<int> labels;
  const auto regions = connected_regions(m.view(), 1, &labels);
  ASSERT_EQ(regions.size(), 4u);
  EXPECT_EQ(regions[0].area, 3);  // the diagonal touches: 8-connectivity
  EXPECT_EQ(regions[0].box.x, 0);
  EXPECT_EQ(regions[0].box.w, 3);
  EXPECT_EQ(regions[0].box.h, 2);
  EXPECT_EQ(regions[1].area, 2);  // top right, found second in raster order
  EXPECT_EQ(regions[2].area, 3);
  EXPECT_DOUBLE_EQ(regions[2].cx, 1.0 / 3.0);
  EXPECT_EQ(labels[0], 1);
  EXPECT_EQ(labels[6], 2);
  EXPECT_EQ(largest_region(regions)->label, 1);  // ties go to the lowest label
}

TEST(Regions, AUShapeMergesIntoOneRegionAndSmallOnesAreDropped) {
  const auto m = mask_from({"#.#.#",
                            "#.#..",
                            "###.."});
  const auto regions = connected_regions(m.view(), 2);
  ASSERT_EQ(regions.size(), 1u);
  EXPECT_EQ(regions[0].area, 7);
  EXPECT_EQ(regions[0].label, 1);
}

TEST(Morphology, OpeningRemovesSpecklesAndKeepsBlocks) {
  auto m = mask_from({"#........",
                      "...####..",
                      "...####..",
                      "...####..",
                      ".......#."});
  open_mask(m.view());
  const auto regions = connected_regions(m.view());
  ASSERT_EQ(regions.size(), 1u);
  EXPECT_EQ(regions[0].area, 12);
  EXPECT_EQ(regions[0].box.x, 3);
}

}  // namespace
