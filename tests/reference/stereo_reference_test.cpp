// The semi-global matching reference on cases small enough to work out by hand: census bits, outside
// costs, one path's recurrence, the winner's checks and sub-pixel offset, the speckle filter, and the
// whole matcher recovering a known shift.
#include <gtest/gtest.h>

#include <bit>
#include <random>

#include "aquavis/error.hpp"
#include "aquavis/reference/stereo_sgm.hpp"
#include "stereo_constants.h"

using namespace aquavis;
using namespace aquavis::reference;

namespace {

HostImage grey(int w, int h) { return HostImage(ImageDesc{w, h, 1, PixelFormat::u8}); }

std::int16_t at(const HostImage& d, int x, int y) { return reinterpret_cast<const std::int16_t*>(d.view().row(y))[x]; }
void set(HostImage& d, int x, int y, std::int16_t v) { reinterpret_cast<std::int16_t*>(d.view().row(y))[x] = v; }

TEST(StereoReference, CensusSetsTheBitsOfDarkerNeighboursInRasterOrder) {
  // A 9x7 image rising in raster order: the 31 neighbours before the centre are darker, the 31 after
  // brighter, so bits 0..30 are set and 31..61 clear.
  HostImage img = grey(9, 7);
  for (int i = 0; i < 63; ++i) img.bytes[std::size_t(i)] = std::uint8_t(i);
  const auto words = census_transform(img.view());
  const std::size_t centre = (3 * 9 + 4) * 2;
  EXPECT_EQ(words[centre], 0x7fffffffu);
  EXPECT_EQ(words[centre + 1], 0u);
  // The corner pixel (0,0) is the darkest: no neighbour (clamped ones equal it) is darker.
  EXPECT_EQ(words[0], 0u);
  EXPECT_EQ(words[1], 0u);
}

TEST(StereoReference, DisparitiesReachingLeftOfTheImageCostTheOutsideCost) {
  HostImage img = grey(6, 2);
  std::mt19937 rng(3);
  for (auto& b : img.bytes) b = std::uint8_t(rng());
  SgmParams p;
  p.num_disparities = 4;
  p.min_disparity = 1;
  p.outside_cost = 17;
  const auto c = census_transform(img.view());
  const auto costs = matching_costs(c, c, 6, 2, p);
  auto distance = [&](int xl, int xr) {
    return std::popcount(c[std::size_t(xl) * 2] ^ c[std::size_t(xr) * 2]) + std::popcount(c[std::size_t(xl) * 2 + 1] ^ c[std::size_t(xr) * 2 + 1]);
  };
  // Row 0, x = 2: disparities 1 and 2 reach right pixels 1 and 0; 3 and 4 fall outside.
  EXPECT_EQ(costs[2 * 4 + 0], distance(2, 1));
  EXPECT_EQ(costs[2 * 4 + 1], distance(2, 0));
  EXPECT_EQ(costs[2 * 4 + 2], 17);
  EXPECT_EQ(costs[2 * 4 + 3], 17);
  EXPECT_EQ(costs[0], 17);  // x = 0 has no right pixel at any disparity >= 1
}

TEST(StereoReference, OnePathFollowsTheRecurrence) {
  // One row of three pixels, three disparities, left to right: L(0) = C(0); then
  // L(p, d) = C(p, d) + min(L(q, d), L(q, d -+ 1) + P1, m + P2) - m.
  const int w = 3, nd = 3;
  const std::vector<std::uint8_t> costs = {5, 0, 9, /**/ 1, 7, 2, /**/ 4, 4, 0};
  HostImage img = grey(w, 1);
  SgmParams p;
  p.num_disparities = nd;
  p.p1 = 2;
  p.p2 = 6;
  const auto l = path_costs(costs, img.view(), {1, 0}, p);
  const std::vector<std::uint16_t> want = {5, 0, 9,
                                           // q = (5, 0, 9), m = 0: d0 min(5, 0+2, 6) = 2 -> 1+2 = 3; d1 min(0, ...) = 0 -> 7;
                                           // d2 min(9, 0+2, 6) = 2 -> 2+2 = 4
                                           3, 7, 4,
                                           // q = (3, 7, 4), m = 3: d0 min(3, 9, 9) = 3 -> 4+3-3 = 4; d1 min(7, 5, 6, 9) = 5 -> 4+5-3 = 6;
                                           // d2 min(4, 9, 9) = 4 -> 0+4-3 = 1
                                           4, 6, 1};
  EXPECT_EQ(l, want);
  // The reverse path starts at the right end: its first pixel is C.
  const auto r = path_costs(costs, img.view(), {-1, 0}, p);
  EXPECT_EQ(r[6], 4);
  EXPECT_EQ(r[7], 4);
  EXPECT_EQ(r[8], 0);
}

TEST(StereoReference, AdaptiveP2ShrinksAtAnIntensityStep) {
  const int nd = 3;
  const std::vector<std::uint8_t> costs = {0, 9, 9, /**/ 9, 9, 0};
  HostImage img = grey(2, 1);
  img.bytes = {10, 74};  // a step of 64
  SgmParams p;
  p.num_disparities = nd;
  p.p1 = 2;
  p.p2 = 40;
  p.p2_gradient = 16;  // P2 = 40 * 16 / (16 + 64) = 8
  const auto l = path_costs(costs, img.view(), {1, 0}, p);
  EXPECT_EQ(l[5], 0 + 8);  // the jump from d0 to d2 costs the shrunken P2
  p.p2_gradient = 0;
  EXPECT_EQ(path_costs(costs, img.view(), {1, 0}, p)[5], 0 + 9);  // min(C(q, 2) = 9, 0 + 40) = 9
}

// Sums of one pixel (w = 1, h = 1) for select_disparities.
HostImage select_one(const std::vector<std::uint16_t>& s, SgmParams p) {
  p.num_disparities = int(s.size());
  HostImage out(disparity_desc(1, 1));
  select_disparities(s, 1, 1, p, out.view());
  return out;
}

TEST(StereoReference, SubPixelOffsetIsTheFlooredParabolaVertex) {
  SgmParams p;
  p.uniqueness = 0;
  p.lr_max_diff = -1;
  // a = 10, S(d*) = 4, b = 6: e = 8, (16 * 4 + 8) / 16 = 4.5 -> 4.
  EXPECT_EQ(at(select_one({20, 10, 4, 6, 20}, p), 0, 0), 16 * 2 + 4);
  // mirrored: (16 * -4 + 8) / 16 = -3.5 -> -4.
  EXPECT_EQ(at(select_one({20, 6, 4, 10, 20}, p), 0, 0), 16 * 2 - 4);
  // a winner at the end of the range has no neighbour pair: no offset.
  EXPECT_EQ(at(select_one({3, 9, 9}, p), 0, 0), 0);
  p.subpixel = false;
  EXPECT_EQ(at(select_one({20, 10, 4, 6, 20}, p), 0, 0), 32);
  // ties go to the smallest disparity
  EXPECT_EQ(at(select_one({7, 5, 9, 5, 8}, p), 0, 0), 16);
}

TEST(StereoReference, UniquenessRejectsAFarRivalWithinTheMargin) {
  SgmParams p;
  p.lr_max_diff = -1;
  p.subpixel = false;
  p.uniqueness = 10;
  // rival 105 at d = 4 (|4 - 1| > 1): 105 * 90 = 9450 < 100 * 100 -> no disparity.
  EXPECT_EQ(at(select_one({200, 100, 101, 200, 105}, p), 0, 0), AQV_STEREO_INVALID);
  // the same cost next to the winner does not count.
  EXPECT_EQ(at(select_one({200, 100, 105, 200, 200}, p), 0, 0), 16);
  // a rival at 112: 112 * 90 = 10080 >= 10000 -> unique.
  EXPECT_EQ(at(select_one({200, 100, 101, 200, 112}, p), 0, 0), 16);
}

TEST(StereoReference, LeftRightCheckComparesWithTheRightImagesWinner) {
  // Two pixels, two disparities. Left pixel 1 wins d = 1 -> right pixel 0, whose candidates are
  // (x = 0, d = 0) and (x = 1, d = 1).
  SgmParams p;
  p.num_disparities = 2;
  p.uniqueness = 0;
  p.subpixel = false;
  p.lr_max_diff = 0;
  // S[x][d]: pixel 0 (5, 9), pixel 1 (8, 6): right pixel 0 sees S(0,0) = 5 < S(1,1) = 6 -> dR = 0 != 1.
  HostImage out(disparity_desc(2, 1));
  select_disparities({5, 9, 8, 6}, 2, 1, p, out.view());
  EXPECT_EQ(at(out, 0, 0), 0);
  EXPECT_EQ(at(out, 1, 0), AQV_STEREO_INVALID);
  p.lr_max_diff = 1;
  select_disparities({5, 9, 8, 6}, 2, 1, p, out.view());
  EXPECT_EQ(at(out, 1, 0), 16);
}

TEST(StereoReference, SpeckleFilterRemovesSmallRegionsOnly) {
  HostImage d(disparity_desc(8, 4));
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) set(d, x, y, std::int16_t(16 * 10 + x));  // one smooth region, steps of 1/16
  set(d, 2, 1, 16 * 30);  // a lone pixel far off
  set(d, 5, 2, 16 * 30);
  set(d, 6, 2, 16 * 31);  // a pair within range 2 of each other
  EXPECT_EQ(filter_speckles(d.view(), 2, 2), 3);
  EXPECT_EQ(at(d, 2, 1), AQV_STEREO_INVALID);
  EXPECT_EQ(at(d, 5, 2), AQV_STEREO_INVALID);
  EXPECT_EQ(at(d, 6, 2), AQV_STEREO_INVALID);
  EXPECT_EQ(at(d, 0, 0), 160);  // the 29-pixel region stays
  set(d, 3, 3, 16 * 30);
  EXPECT_EQ(filter_speckles(d.view(), 0, 2), 0);  // size 0: off
  EXPECT_EQ(at(d, 3, 3), 16 * 30);
}

TEST(StereoReference, MatcherRecoversAShiftedTexture) {
  // left(x) = T(x), right(x) = T(x + shift): the left pixel x is the right pixel x - shift.
  const int w = 64, h = 32, shift = 5;
  HostImage left = grey(w, h), right = grey(w, h);
  std::mt19937 rng(7);
  for (auto& b : left.bytes) b = std::uint8_t(rng());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) right.view().row(y)[x] = x + shift < w ? left.view().row(y)[x + shift] : std::uint8_t(rng());
  SgmParams p;
  p.num_disparities = 16;
  const HostImage d = sgm_disparity(left.view(), right.view(), p);
  int exact = 0, total = 0;
  for (int y = 0; y < h; ++y)
    for (int x = shift; x < w; ++x) {
      ++total;
      if (at(d, x, y) >= 0 && std::abs(at(d, x, y) - 16 * shift) <= 8) ++exact;  // within half a pixel
    }
  EXPECT_GT(exact, total * 95 / 100);
}

TEST(StereoReference, BadParametersAreNamed) {
  SgmParams p;
  p.p1 = 50;
  p.p2 = 20;
  try {
    check_sgm_params(p);
    FAIL() << "p1 > p2 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("p1"), std::string::npos) << e.what();
  }
  p = SgmParams{};
  p.paths = 5;
  EXPECT_THROW(check_sgm_params(p), Error);
  p = SgmParams{};
  p.min_disparity = -1;
  EXPECT_THROW(check_sgm_params(p), Error);
  HostImage a = grey(4, 4), b = grey(5, 4);
  EXPECT_THROW(sgm_disparity(a.view(), b.view(), SgmParams{}), Error);
}

}  // namespace
