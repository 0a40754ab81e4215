// Every backend's stereo matcher against the reference (reference/stereo_sgm.cpp): the disparities
// before the speckle filter must be identical, bit for bit (docs/numerics.md: integer arithmetic only),
// over sizes that are not multiples of anything, disparity counts that are not powers of two, a minimum
// disparity, 4 and 8 paths, a gradient-adaptive P2, and each post-check off and on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <string>

#include "aquavis/device.hpp"
#include "aquavis/error.hpp"
#include "aquavis/ops/stereo_matcher.hpp"
#include "aquavis/reference/stereo_sgm.hpp"
#include "aquavis/stereo_depth.hpp"
#include "stereo_constants.h"
#include "support/backends.hpp"

using namespace aquavis;
using reference::SgmParams;

namespace {

struct Pair {
  HostImage left, right;
};

// A textured scene: a slanted background plane and a nearer box, the right view rendered by shifting
// each left pixel by its disparity (nearer pixels win), plus noise. `base` is the plane's disparity.
Pair make_pair(int w, int h, int base, int box_extra, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> texel(0, 255), noise(-3, 3);
  const int cells_w = w / 3 + 2, cells_h = h / 3 + 2;
  std::vector<int> cells(std::size_t(cells_w) * std::size_t(cells_h));
  for (int& c : cells) c = texel(rng);
  Pair p{HostImage(ImageDesc{w, h, 1, PixelFormat::u8}), HostImage(ImageDesc{w, h, 1, PixelFormat::u8})};
  auto texture = [&](int x, int y) { return cells[std::size_t(std::clamp(y / 3, 0, cells_h - 1)) * std::size_t(cells_w) + std::size_t(std::clamp(x / 3, 0, cells_w - 1))]; };
  std::vector<int> depth_owner(std::size_t(w) * std::size_t(h), -1);
  std::fill(p.right.bytes.begin(), p.right.bytes.end(), std::uint8_t(0));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool in_box = x > w / 3 && x < 2 * w / 3 && y > h / 4 && y < 3 * h / 4;
      const int d = base + x * 3 / std::max(1, w) + (in_box ? box_extra : 0);
      const int v = std::clamp(texture(x, y) + noise(rng), 0, 255);
      p.left.view().row(y)[x] = std::uint8_t(v);
      const int xr = x - d;
      if (xr < 0) continue;
      int& owner = depth_owner[std::size_t(y) * std::size_t(w) + std::size_t(xr)];
      if (owner < d) {
        owner = d;
        p.right.view().row(y)[xr] = std::uint8_t(std::clamp(v + noise(rng), 0, 255));
      }
    }
  for (int y = 0; y < h; ++y)  // occluded holes of the right view: more texture
    for (int x = 0; x < w; ++x)
      if (depth_owner[std::size_t(y) * std::size_t(w) + std::size_t(x)] < 0) p.right.view().row(y)[x] = std::uint8_t(texel(rng));
  return p;
}

HostImage reference_disparity(const Pair& pair, const SgmParams& params) {
  const int w = pair.left.desc.width, h = pair.left.desc.height;
  const auto costs = reference::matching_costs(reference::census_transform(pair.left.view()), reference::census_transform(pair.right.view()),
                                               w, h, params);
  HostImage out(reference::disparity_desc(w, h));
  reference::select_disparities(reference::aggregated_costs(costs, pair.left.view(), params), w, h, params, out.view());
  return out;
}

struct Case {
  const char* name;
  int width, height, base, box_extra;
  SgmParams params;
};

SgmParams with(int md, int nd, int paths, int p2_gradient, int uniqueness, int lr, bool subpixel) {
  SgmParams p;
  p.min_disparity = md;
  p.num_disparities = nd;
  p.paths = paths;
  p.p2_gradient = p2_gradient;
  p.uniqueness = uniqueness;
  p.lr_max_diff = lr;
  p.subpixel = subpixel;
  return p;
}

const Case kCases[] = {
    {"defaults_8_paths", 61, 37, 5, 6, with(0, 16, 8, 0, 10, 1, true)},
    {"four_paths", 53, 29, 4, 5, with(0, 16, 4, 0, 10, 1, true)},
    {"odd_disparity_count_and_minimum", 67, 31, 9, 4, with(3, 21, 8, 0, 10, 1, true)},
    {"adaptive_p2", 47, 33, 6, 7, with(0, 24, 8, 16, 10, 1, true)},
    {"checks_off", 45, 27, 3, 6, with(0, 13, 8, 0, 0, -1, false)},
    {"strict_lr_high_uniqueness", 59, 23, 7, 5, with(2, 19, 8, 8, 40, 0, true)},
    {"one_disparity", 17, 9, 0, 0, with(0, 1, 8, 0, 10, 1, true)},
    {"one_row_and_one_column", 1, 1, 0, 0, with(0, 4, 8, 0, 10, 1, true)},
    {"wide_range_narrow_image", 23, 19, 2, 3, with(0, 40, 8, 4, 10, 1, true)},
    // The benchmark's size (aquavis bench --stages stereo) with the defaults.
    {"bench_size_defaults", 450, 375, 20, 12, SgmParams{}},
};

class StereoParity : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(StereoParity, DisparitiesEqualTheReference) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  std::uint32_t seed = 11;
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.name);
    const Pair pair = make_pair(c.width, c.height, c.base, c.box_extra, seed++);
    const HostImage want = reference_disparity(pair, c.params);
    auto matcher = make_stereo_matcher(*device, c.width, c.height, c.params);
    auto stream = device->create_stream();
    auto left = device->create_image(pair.left.desc), right = device->create_image(pair.right.desc);
    auto out = device->create_image(matcher->output_desc());
    device->upload(*stream, pair.left.view(), *left);
    device->upload(*stream, pair.right.view(), *right);
    // Twice on one op: the second run must not depend on the first's leftovers.
    for (int run = 0; run < 2; ++run) {
      HostImage got(matcher->output_desc());
      matcher->enqueue(*stream, *left, *right, *out);
      device->download(*stream, *out, got.view());
      stream->finish();
      int mismatches = 0, first_x = -1, first_y = -1;
      for (int y = 0; y < c.height; ++y)
        for (int x = 0; x < c.width; ++x) {
          const auto g = reinterpret_cast<const std::int16_t*>(got.view().row(y))[x];
          const auto e = reinterpret_cast<const std::int16_t*>(want.view().row(y))[x];
          if (g != e && mismatches++ == 0) first_x = x, first_y = y;
        }
      EXPECT_EQ(mismatches, 0) << "run " << run << ": first at (" << first_x << ", " << first_y << ")";
    }
  }
}

TEST_P(StereoParity, TheMatcherFindsTheDisparityOfATexturedPlane) {
  // Not parity: the output means something. A fronto-parallel plane at disparity 7 (the left edge band
  // aside) must come out at 7 px on nearly every pixel.
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const int w = 80, h = 48;
  const Pair pair = make_pair(w, h, 7, 0, 99);
  auto matcher = make_stereo_matcher(*device, w, h, with(0, 16, 8, 0, 10, 1, true));
  auto stream = device->create_stream();
  auto left = device->create_image(pair.left.desc), right = device->create_image(pair.right.desc);
  auto out = device->create_image(matcher->output_desc());
  HostImage got(matcher->output_desc());
  device->upload(*stream, pair.left.view(), *left);
  device->upload(*stream, pair.right.view(), *right);
  matcher->enqueue(*stream, *left, *right, *out);
  device->download(*stream, *out, got.view());
  stream->finish();
  int near = 0, total = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 16; x < w; ++x) {
      const int d = reinterpret_cast<const std::int16_t*>(got.view().row(y))[x];
      ++total;
      // The plane's x-slant adds up to 2 px (make_pair); the right view is rendered per whole pixel.
      if (d >= 0 && std::abs(d - 16 * 8) <= 24) ++near;
    }
  EXPECT_GT(near, total * 9 / 10);
}

TEST_P(StereoParity, BadSpecsAndImagesAreRejected) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  EXPECT_THROW(make_stereo_matcher(*device, 0, 10, SgmParams{}), Error);
  SgmParams bad;
  bad.num_disparities = AQV_STEREO_MAX_DISPARITIES + 1;
  EXPECT_THROW(make_stereo_matcher(*device, 10, 10, bad), Error);
  bad = SgmParams{};
  bad.paths = 6;
  EXPECT_THROW(make_stereo_matcher(*device, 10, 10, bad), Error);
  bad = SgmParams{};
  bad.p2 = AQV_STEREO_MAX_P2 + 1;
  EXPECT_THROW(make_stereo_matcher(*device, 10, 10, bad), Error);
  auto matcher = make_stereo_matcher(*device, 12, 8, SgmParams{});
  auto stream = device->create_stream();
  auto grey = device->create_image(ImageDesc{12, 8, 1, PixelFormat::u8});
  auto other = device->create_image(ImageDesc{13, 8, 1, PixelFormat::u8});
  auto out = device->create_image(matcher->output_desc());
  EXPECT_THROW(matcher->enqueue(*stream, *grey, *other, *out), Error);
  EXPECT_THROW(matcher->enqueue(*stream, *grey, *grey, *grey), Error);
}

TEST_P(StereoParity, RegionOfInterestEqualsTheReferenceOnItsReach) {
  // StereoDepth with a region: inside, the reference run on the crop that reaches left of the region by
  // the largest disparity; outside, no disparity.
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const int w = 80, h = 48, x0 = 30, y0 = 10, rw = 30, rh = 20;
  const Pair pair = make_pair(w, h, 5, 4, 123);
  SgmParams p = with(2, 14, 8, 32, 0, -1, true);
  StereoDepth depth(*device, w, h, p, Box{double(x0), double(y0), double(rw), double(rh)});
  const HostImage got = depth.disparity(pair.left.view(), pair.right.view());
  const int reach = p.min_disparity + p.num_disparities - 1, cx0 = x0 - reach, cw = x0 + rw - cx0;
  Pair crop{HostImage(ImageDesc{cw, rh, 1, PixelFormat::u8}), HostImage(ImageDesc{cw, rh, 1, PixelFormat::u8})};
  for (int y = 0; y < rh; ++y) {
    std::memcpy(crop.left.view().row(y), pair.left.view().row(y0 + y) + cx0, std::size_t(cw));
    std::memcpy(crop.right.view().row(y), pair.right.view().row(y0 + y) + cx0, std::size_t(cw));
  }
  const HostImage want = reference_disparity(crop, p);
  int mismatches = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const auto g = reinterpret_cast<const std::int16_t*>(got.view().row(y))[x];
      const bool inside = x >= x0 && x < x0 + rw && y >= y0 && y < y0 + rh;
      const std::int16_t e = inside ? reinterpret_cast<const std::int16_t*>(want.view().row(y - y0))[x - cx0] : std::int16_t(AQV_STEREO_INVALID);
      mismatches += g != e;
    }
  EXPECT_EQ(mismatches, 0);
  EXPECT_THROW(StereoDepth(*device, w, h, p, Box{100, 0, 10, 10}), Error);  // a region that leaves no pixel
}

INSTANTIATE_TEST_SUITE_P(Devices, StereoParity, testing::ValuesIn(test::device_cases()), test::case_name);

}  // namespace
