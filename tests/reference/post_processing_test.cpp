// Morphology and connected regions of the reference, on hand-made masks.
#include <gtest/gtest.h>

#include "aquavis/error.hpp"
#include "aquavis/reference/downscale.hpp"
#include "aquavis/reference/morphology.hpp"
#include "aquavis/reference/regions.hpp"

using namespace aquavis;
using namespace aquavis::reference;

namespace {

// '#' is 255, '+' 127 (a shadow label), anything else 0.
HostImage mask_from(const std::vector<std::string>& rows) {
  HostImage m(ImageDesc{int(rows[0].size()), int(rows.size()), 1, PixelFormat::u8});
  for (std::size_t y = 0; y < rows.size(); ++y)
    for (std::size_t x = 0; x < rows[y].size(); ++x)
      m.bytes[y * rows[0].size() + x] = rows[y][x] == '#' ? 255 : rows[y][x] == '+' ? 127 : 0;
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

TEST(Regions, DropSmallRegionsClearsOnlyThe255PixelsOfSmallRegions) {
  // A blob of 3 pixels and one of 30, with 127 pixels beside and between them (never a region).
  auto m = mask_from({"##+.........",
                      "#.+..######.",
                      "....+######.",
                      ".+..+######.",
                      "....+######.",
                      "..+.+######.",
                      "+..........+"});
  const auto want = mask_from({"..+.........",
                               "..+..######.",
                               "....+######.",
                               ".+..+######.",
                               "....+######.",
                               "..+.+######.",
                               "+..........+"});
  const auto before = connected_regions(m.view(), 10);
  EXPECT_EQ(drop_small_regions(m.view(), 10), 3);
  EXPECT_EQ(m.bytes, want.bytes);
  const auto after = connected_regions(m.view(), 10);  // the kept regions do not change
  ASSERT_EQ(before.size(), 1u);
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0].area, 30);
  EXPECT_EQ(after[0].box, before[0].box);
  EXPECT_EQ(after[0].cx, before[0].cx);
  EXPECT_EQ(after[0].cy, before[0].cy);
  // min_area 1 keeps everything; a min_area above every region clears every 255 pixel and no other.
  auto all = mask_from({"##+", "#.+"});
  const auto copy = all;
  EXPECT_EQ(drop_small_regions(all.view(), 1), 0);
  EXPECT_EQ(all.bytes, copy.bytes);
  EXPECT_EQ(drop_small_regions(all.view(), 4), 3);
  EXPECT_EQ(all.bytes, mask_from({"..+", "..+"}).bytes);
}

TEST(Morphology, OpeningRemovesSpecklesAndKeepsBlocks) {
  auto m = mask_from({"#........",
                      "...####..",
                      "...####..",
                      "...####..",
                      ".......#."});
  apply_morphology(m.view(), "ed");
  const auto regions = connected_regions(m.view());
  ASSERT_EQ(regions.size(), 1u);
  EXPECT_EQ(regions[0].area, 12);
  EXPECT_EQ(regions[0].box.x, 3);
}

TEST(Morphology, PassesRunInTheGivenOrder) {
  // A closing ("de") fills the one-pixel gap an opening ("ed") would widen; the borders ignore what is
  // outside the image, so a full mask stays full under erosion.
  const auto gap = mask_from({"#####",
                              "##.##",
                              "#####"});
  auto closed = gap;
  apply_morphology(closed.view(), "de");
  EXPECT_EQ(connected_regions(closed.view())[0].area, 15);
  auto opened = gap;
  apply_morphology(opened.view(), "ed");
  const auto halves = connected_regions(opened.view());  // the gap splits it: columns 0-1 and 3-4
  ASSERT_EQ(halves.size(), 2u);
  EXPECT_EQ(halves[0].area, 6);
  EXPECT_EQ(halves[1].box.x, 3);
  auto full = mask_from({"###", "###"});
  apply_morphology(full.view(), "eeee");
  EXPECT_EQ(connected_regions(full.view())[0].area, 6);
  auto untouched = gap;
  apply_morphology(untouched.view(), "");
  EXPECT_EQ(untouched.bytes, gap.bytes);
}

TEST(Morphology, ABadPassListIsAClearError) {
  auto m = mask_from({"#"});
  EXPECT_THROW(apply_morphology(m.view(), "eo"), Error);
  EXPECT_THROW(apply_morphology(m.view(), std::string(17, 'd')), Error);
  try {
    apply_morphology(m.view(), "edx");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("edx"), std::string::npos) << e.what();
  }
}

TEST(Downscale, BlockMeansRoundHalfUp) {
  HostImage img(ImageDesc{5, 3, 1, PixelFormat::u8});  // 2x2 blocks: the last column and row are left out
  const std::uint8_t v[15] = {0, 1, 10, 10, 99,  //
                              1, 1, 10, 11, 99,  //
                              99, 99, 99, 99, 99};
  std::copy(v, v + 15, img.bytes.begin());
  const ImageDesc out_desc = downscaled_desc(img.desc, 2);
  ASSERT_EQ(out_desc, (ImageDesc{2, 1, 1, PixelFormat::u8}));
  HostImage out(out_desc);
  downscale_area(img.view(), 2, out.view());
  EXPECT_EQ(out.bytes[0], 1);   // (0+1+1+1 + 2) / 4 = 1 (mean 0.75 rounds up)
  EXPECT_EQ(out.bytes[1], 10);  // (10+10+10+11 + 2) / 4 = 10 (mean 10.25)
}

TEST(Downscale, ChannelsStaySeparateAndFactorOneCopies) {
  HostImage img(ImageDesc{2, 2, 3, PixelFormat::u8});
  for (std::size_t i = 0; i < img.bytes.size(); ++i) img.bytes[i] = std::uint8_t(i % 3 == 0 ? 200 : i % 3 == 1 ? 50 : 3);
  HostImage out(downscaled_desc(img.desc, 2));
  downscale_area(img.view(), 2, out.view());
  EXPECT_EQ(out.bytes, (std::vector<std::uint8_t>{200, 50, 3}));
  HostImage same(downscaled_desc(img.desc, 1));
  downscale_area(img.view(), 1, same.view());
  EXPECT_EQ(same.bytes, img.bytes);
}

TEST(Downscale, BadFactorsAndSizesAreClearErrors) {
  const ImageDesc d{16, 8, 1, PixelFormat::u8};
  EXPECT_THROW(downscaled_desc(d, 0), Error);
  EXPECT_THROW(downscaled_desc(d, 9), Error);
  EXPECT_THROW(downscaled_desc(ImageDesc{16, 7, 1, PixelFormat::u8}, 8), Error);
  EXPECT_THROW(downscaled_desc(ImageDesc{16, 8, 1, PixelFormat::f32}, 2), Error);
}

}  // namespace
