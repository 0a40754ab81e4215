// Every backend's mask post-processing (region of interest, 3x3 morphology, 8-connected regions) and
// area downscaling against the reference: the processed mask, the regions (labels, areas, boxes,
// centroids) and the foreground count must be identical (docs/numerics.md: integer arithmetic only),
// with RegionParams::mask_min_area off (the default) and on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "aquavis/device.hpp"
#include "aquavis/error.hpp"
#include "aquavis/reference/downscale.hpp"
#include "aquavis/reference/morphology.hpp"
#include "aquavis/reference/regions.hpp"
#include "support/backends.hpp"
#include "aquavis/ops/downscale.hpp"
#include "aquavis/ops/mask_regions.hpp"

using namespace aquavis;

namespace {

enum class Pattern { noise, snake, checker, full, empty, blobs };

// `density` is the share of 255 pixels for noise; the other patterns ignore it.
HostImage make_mask(int w, int h, Pattern pattern, double density, std::uint32_t seed) {
  HostImage m(ImageDesc{w, h, 1, PixelFormat::u8});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool on = false;
      switch (pattern) {
        case Pattern::noise: on = u(rng) < density; break;
        // One region winding through the whole image (rows joined at alternate ends): the longest
        // union-find chains.
        case Pattern::snake: on = y % 2 == 0 || (y % 4 == 1 ? x == w - 1 : x == 0); break;
        case Pattern::checker: on = (x + y) % 2 == 0; break;  // one region through diagonals only
        case Pattern::full: on = true; break;
        case Pattern::empty: on = false; break;
        case Pattern::blobs: {
          const double cx = w * 0.3, cy = h * 0.4, r = std::max(2.0, std::min(w, h) * 0.2);
          on = (x - cx) * (x - cx) + (y - cy) * (y - cy) < r * r || (x > w * 0.6 && x < w * 0.9 && y > h * 0.5) ||
               u(rng) < 0.02;
          break;
        }
      }
      m.view().row(y)[x] = on ? 255 : 0;
    }
  return m;
}

struct Config {
  const char* name;
  int width, height;
  Pattern pattern;
  double density;
  const char* morphology;
  std::int64_t min_area;
  bool roi;
};

const std::vector<Config>& configs() {
  static const std::vector<Config> list = {
      {"1x1_full", 1, 1, Pattern::full, 0, "", 1, false},
      {"1x1_full_open", 1, 1, Pattern::full, 0, "ed", 1, false},
      {"1x37_noise", 1, 37, Pattern::noise, 0.5, "", 1, false},
      {"37x1_noise", 37, 1, Pattern::noise, 0.5, "d", 1, false},
      {"13x7_noise_roi", 13, 7, Pattern::noise, 0.6, "", 1, true},
      {"64x48_empty", 64, 48, Pattern::empty, 0, "ed", 1, false},
      {"64x48_full_roi", 64, 48, Pattern::full, 0, "ed", 1, true},
      {"65x47_checker", 65, 47, Pattern::checker, 0, "", 1, false},
      {"66x45_snake", 66, 45, Pattern::snake, 0, "", 1, false},
      {"159x121_noise_sparse_many_regions", 159, 121, Pattern::noise, 0.1, "", 1, false},
      {"160x120_noise_percolating", 160, 120, Pattern::noise, 0.6, "", 1, false},
      {"160x120_noise_open_min20", 160, 120, Pattern::noise, 0.45, "ed", 20, false},
      {"161x119_noise_close", 161, 119, Pattern::noise, 0.3, "de", 5, true},
      {"162x118_blobs_eedd", 162, 118, Pattern::blobs, 0, "eedd", 20, false},
      {"163x117_blobs_dddde", 163, 117, Pattern::blobs, 0, "dddde", 1, true},
      {"641x481_noise_open", 641, 481, Pattern::noise, 0.5, "ed", 20, true},
      {"640x480_snake", 640, 480, Pattern::snake, 0, "", 1, false},
  };
  return list;
}

HostImage make_roi(int w, int h) {  // a rectangle with a hole
  HostImage r(ImageDesc{w, h, 1, PixelFormat::u8});
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool inside = x >= w / 8 && x < w - w / 8 && y >= h / 10;
      const bool hole = x > w / 2 && x < w / 2 + w / 6 && y > h / 2 && y < h / 2 + h / 6;
      r.view().row(y)[x] = inside && !hole ? 255 : 0;
    }
  return r;
}

// The CPU reference of MaskRegions: roi, morphology, regions, foreground count.
RegionList expected(HostImage& mask, const HostImage* roi, const Config& c) {
  if (roi)
    for (std::size_t i = 0; i < mask.bytes.size(); ++i) mask.bytes[i] = std::uint8_t(mask.bytes[i] & roi->bytes[i]);
  reference::apply_morphology(mask.view(), c.morphology);
  RegionList want;
  want.regions = reference::connected_regions(mask.view(), c.min_area);
  want.foreground_pixels = std::count(mask.bytes.begin(), mask.bytes.end(), std::uint8_t(255));
  return want;
}

std::string first_difference(const RegionList& got, const RegionList& want) {
  if (got.foreground_pixels != want.foreground_pixels)
    return "foreground " + std::to_string(got.foreground_pixels) + ", reference " + std::to_string(want.foreground_pixels);
  if (got.regions.size() != want.regions.size())
    return std::to_string(got.regions.size()) + " regions, reference " + std::to_string(want.regions.size());
  for (std::size_t i = 0; i < got.regions.size(); ++i) {
    const auto &g = got.regions[i], &w = want.regions[i];
    if (g.label != w.label || g.area != w.area || !(g.box == w.box) || g.cx != w.cx || g.cy != w.cy)
      return "region " + std::to_string(i) + ": label " + std::to_string(g.label) + " area " + std::to_string(g.area) + " box " +
             std::to_string(g.box.x) + "," + std::to_string(g.box.y) + "," + std::to_string(g.box.w) + "," + std::to_string(g.box.h) +
             " centroid " + std::to_string(g.cx) + "," + std::to_string(g.cy) + "; reference label " + std::to_string(w.label) +
             " area " + std::to_string(w.area) + " box " + std::to_string(w.box.x) + "," + std::to_string(w.box.y) + "," +
             std::to_string(w.box.w) + "," + std::to_string(w.box.h) + " centroid " + std::to_string(w.cx) + "," + std::to_string(w.cy);
  }
  return {};
}

class RegionsParity : public testing::TestWithParam<std::tuple<test::DeviceCase, int>> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(RegionsParity, MaskAndRegionsEqualTheReference) {
  const auto& [device_case, index] = GetParam();
  const Config& c = configs()[std::size_t(index)];
  AQV_OPEN_DEVICE_OR_SKIP(device, device_case);
  const ImageDesc desc{c.width, c.height, 1, PixelFormat::u8};
  RegionParams params;
  params.morphology = c.morphology;
  params.min_area = c.min_area;
  auto regions = make_mask_regions(*device, params, desc);
  EXPECT_EQ(regions->mask_desc(), desc);
  auto stream = device->create_stream();
  auto mask = device->create_image(desc);
  std::unique_ptr<DeviceImage> roi_image;
  const HostImage roi = make_roi(c.width, c.height);
  if (c.roi) {
    roi_image = device->create_image(desc);
    device->upload(*stream, roi.view(), *roi_image);
  }
  // Three frames through one MaskRegions: nothing of a frame may leak into the next.
  for (std::uint32_t frame = 0; frame < 3; ++frame) {
    HostImage want_mask = make_mask(c.width, c.height, c.pattern, c.density, 17u * frame + std::uint32_t(index));
    device->upload(*stream, want_mask.view(), *mask);
    regions->enqueue(*stream, *mask, roi_image.get());
    HostImage got_mask(desc);
    device->download(*stream, *mask, got_mask.view());
    stream->finish();
    const RegionList got = regions->collect(*stream);
    const RegionList want = expected(want_mask, c.roi ? &roi : nullptr, c);
    ASSERT_EQ(got_mask.bytes, want_mask.bytes) << "processed mask of frame " << frame;
    ASSERT_EQ(first_difference(got, want), "") << "frame " << frame;
  }
}

TEST(RegionsParityConfigs, CoverManyRegionsAndOneWindingRegion) {
  // The sparse-noise case must overflow the first download (AQV_REGION_INITIAL_CAPACITY records) so that
  // the re-collection path runs; the snake is one region.
  HostImage sparse = make_mask(159, 121, Pattern::noise, 0.1, 9);
  EXPECT_GT(reference::connected_regions(sparse.view()).size(), 1000u);
  EXPECT_EQ(reference::connected_regions(make_mask(66, 45, Pattern::snake, 0, 0).view()).size(), 1u);
  EXPECT_EQ(reference::connected_regions(make_mask(65, 47, Pattern::checker, 0, 0).view()).size(), 1u);
}

// RegionParams::mask_min_area: random blobs of many sizes (discs and rectangles of 1 to ~400 pixels, some
// touching) in 255, and blobs and specks of 127 (a shadow label: morphology takes it as a byte like any
// other, the regions and the filter ignore it).
HostImage make_blob_mask(int w, int h, std::uint32_t seed) {
  HostImage m(ImageDesc{w, h, 1, PixelFormat::u8});
  std::mt19937 rng(seed);
  auto coord = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };
  const int blobs = std::max(4, w * h / 150);
  for (int b = 0; b < blobs; ++b) {
    const std::uint8_t value = b % 4 == 2 ? 127 : 255;
    const int cx = coord(w), cy = coord(h);
    const int r = std::uniform_int_distribution<int>(0, b % 3 == 0 ? 11 : 3)(rng);
    const bool disc = b % 2 == 0;
    for (int y = std::max(0, cy - r); y <= std::min(h - 1, cy + r); ++y)
      for (int x = std::max(0, cx - r); x <= std::min(w - 1, cx + (disc ? r : 2 * r)); ++x)
        if (!disc || (x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) m.view().row(y)[x] = value;
  }
  for (int k = 0; k < std::max(4, w * h / 40); ++k) m.view().row(coord(h))[coord(w)] = k % 2 ? 255 : 127;  // specks
  return m;
}

struct MinAreaConfig {
  const char* name;
  int width, height;
};

const std::vector<MinAreaConfig>& min_area_configs() {
  // Widths that are not multiples of 4 end rows (and the mask) inside a 32-bit word of the GPU kernels.
  static const std::vector<MinAreaConfig> list = {
      {"37x23", 37, 23}, {"1x37", 1, 37}, {"37x1", 37, 1}, {"64x48", 64, 48}, {"161x119", 161, 119}, {"203x97", 203, 97},
  };
  return list;
}

class RegionsMaskMinArea : public testing::TestWithParam<std::tuple<test::DeviceCase, int>> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(RegionsMaskMinArea, TheFilteredMaskEqualsTheReferenceAndTheRegionsDoNotChange) {
  const auto& [device_case, index] = GetParam();
  const MinAreaConfig& c = min_area_configs()[std::size_t(index)];
  AQV_OPEN_DEVICE_OR_SKIP(device, device_case);
  const ImageDesc desc{c.width, c.height, 1, PixelFormat::u8};
  auto stream = device->create_stream();
  auto mask_off = device->create_image(desc), mask_on = device->create_image(desc), roi_image = device->create_image(desc);
  const HostImage roi = make_roi(c.width, c.height);
  device->upload(*stream, roi.view(), *roi_image);
  const std::int64_t larger_than_any = std::int64_t(desc.pixels()) + 1;
  std::int64_t cleared = 0, kept_127 = 0;
  for (const char* morphology : {"", "ed", "de"})
    for (const bool with_roi : {false, true})
      for (const std::int64_t min_area : {std::int64_t(1), std::int64_t(5), std::int64_t(50), larger_than_any, std::int64_t(1) << 40}) {
        SCOPED_TRACE(std::string("morphology '") + morphology + "', roi " + (with_roi ? "yes" : "no") + ", min_area " +
                     std::to_string(min_area));
        RegionParams params;
        params.morphology = morphology;
        params.min_area = min_area;
        auto off = make_mask_regions(*device, params, desc);
        params.mask_min_area = true;
        auto on = make_mask_regions(*device, params, desc);
        // Two frames through the same objects: nothing of a frame may leak into the next.
        for (std::uint32_t frame = 0; frame < 2; ++frame) {
          const HostImage input = make_blob_mask(c.width, c.height, 1000u * std::uint32_t(index) + 7u * frame + std::uint32_t(min_area % 97));
          device->upload(*stream, input.view(), *mask_off);
          device->upload(*stream, input.view(), *mask_on);
          off->enqueue(*stream, *mask_off, with_roi ? roi_image.get() : nullptr);
          on->enqueue(*stream, *mask_on, with_roi ? roi_image.get() : nullptr);
          HostImage got_off(desc), got_on(desc);
          device->download(*stream, *mask_off, got_off.view());
          device->download(*stream, *mask_on, got_on.view());
          stream->finish();
          const RegionList regions_off = off->collect(*stream), regions_on = on->collect(*stream);

          Config ref{c.name, c.width, c.height, Pattern::blobs, 0, morphology, min_area, with_roi};
          HostImage want = input;
          const RegionList want_regions = expected(want, with_roi ? &roi : nullptr, ref);
          ASSERT_EQ(got_off.bytes, want.bytes) << "unfiltered mask of frame " << frame;
          ASSERT_EQ(first_difference(regions_off, want_regions), "") << "frame " << frame << ", option off";
          ASSERT_EQ(first_difference(regions_on, want_regions), "") << "frame " << frame << ", option on";
          const std::int64_t n = reference::drop_small_regions(want.view(), min_area);
          ASSERT_EQ(got_on.bytes, want.bytes) << "filtered mask of frame " << frame;
          cleared += n;
          kept_127 += std::count(want.bytes.begin(), want.bytes.end(), std::uint8_t(127));
          if (min_area > std::int64_t(desc.pixels())) {
            ASSERT_EQ(std::count(got_on.bytes.begin(), got_on.bytes.end(), std::uint8_t(255)), 0) << "frame " << frame;
          }
        }
      }
  EXPECT_GT(cleared, 0) << "the masks should have regions below min_area";
  EXPECT_GT(kept_127, 0) << "the masks should keep 127 pixels through the filter";
}

class RegionsErrors : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(RegionsErrors, BadParametersAndImagesAreClearErrors) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const ImageDesc desc{32, 16, 1, PixelFormat::u8};
  RegionParams bad;
  bad.morphology = "eox";
  EXPECT_THROW(make_mask_regions(*device, bad, desc), Error);
  bad.morphology = std::string(17, 'e');
  EXPECT_THROW(make_mask_regions(*device, bad, desc), Error);
  bad.morphology = "ed";
  bad.min_area = 0;
  EXPECT_THROW(make_mask_regions(*device, bad, desc), Error);
  EXPECT_THROW(make_mask_regions(*device, RegionParams{}, ImageDesc{32, 16, 3, PixelFormat::u8}), Error);
  auto regions = make_mask_regions(*device, RegionParams{}, desc);
  auto stream = device->create_stream();
  auto wrong = device->create_image(ImageDesc{33, 16, 1, PixelFormat::u8});
  EXPECT_THROW(regions->enqueue(*stream, *wrong, nullptr), Error);
  auto mask = device->create_image(desc);
  EXPECT_THROW(regions->enqueue(*stream, *mask, wrong.get()), Error);
  EXPECT_THROW(make_downscale(*device, ImageDesc{32, 16, 1, PixelFormat::u8}, 0), Error);
  EXPECT_THROW(make_downscale(*device, ImageDesc{32, 16, 1, PixelFormat::u8}, 9), Error);
  EXPECT_THROW(make_downscale(*device, ImageDesc{7, 16, 1, PixelFormat::u8}, 8), Error);
}

// Masks with shadows (background models with shadow_label 127): 0, 127 and 255. Morphology is the min /
// max of bytes on every backend, so the 255 pixels after it are those of the binary mask (127 -> 0)
// after it, and regions and the foreground count take 255 only: a shadow is never foreground, not even
// next to an object (erosion there gives 127, dilation 255 only from a 255 neighbour).
class RegionsShadowLabels : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

HostImage shadow_labelled_mask(int w, int h, std::uint32_t seed) {
  HostImage m = make_mask(w, h, Pattern::blobs, 0, seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t& v = m.view().row(y)[x];
      // A shadow band beside the blobs, touching them, and scattered 127s and 255s.
      if (v == 0 && x > 1 && m.view().row(y)[x - 2] == 255) v = 127;
      const double r = u(rng);
      if (v == 0 && r < 0.15) v = 127;
      else if (v == 0 && r < 0.25) v = 255;
      else if (v == 255 && r < 0.05) v = 127;
    }
  return m;
}

TEST_P(RegionsShadowLabels, OnlyThe255PixelsAreForegroundThroughMorphologyAndRegions) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  struct Case {
    int width, height;
    const char* morphology;
    bool roi;
  };
  const Case cases[] = {{13, 7, "ed", false}, {160, 120, "ed", false}, {161, 119, "de", true},
                        {162, 118, "eedd", false}, {641, 481, "ed", true}, {64, 48, "", true}};
  for (const Case& c : cases) {
    SCOPED_TRACE(std::to_string(c.width) + "x" + std::to_string(c.height) + " '" + c.morphology + "'" + (c.roi ? " roi" : ""));
    const ImageDesc desc{c.width, c.height, 1, PixelFormat::u8};
    RegionParams params;
    params.morphology = c.morphology;
    params.min_area = 3;
    const Config config{"shadows", c.width, c.height, Pattern::blobs, 0, c.morphology, params.min_area, c.roi};
    auto regions = make_mask_regions(*device, params, desc);
    auto stream = device->create_stream();
    auto mask = device->create_image(desc);
    const HostImage roi = make_roi(c.width, c.height);
    std::unique_ptr<DeviceImage> roi_image;
    if (c.roi) {
      roi_image = device->create_image(desc);
      device->upload(*stream, roi.view(), *roi_image);
    }
    HostImage labelled = shadow_labelled_mask(c.width, c.height, std::uint32_t(c.width * 31 + c.height));
    ASSERT_GT(std::count(labelled.bytes.begin(), labelled.bytes.end(), std::uint8_t(127)), 0);
    HostImage binary = labelled;
    for (auto& b : binary.bytes) b = b == 255 ? 255 : 0;
    device->upload(*stream, labelled.view(), *mask);
    regions->enqueue(*stream, *mask, roi_image.get());
    HostImage got_mask(desc);
    device->download(*stream, *mask, got_mask.view());
    stream->finish();
    const RegionList got = regions->collect(*stream);
    const RegionList want = expected(labelled, c.roi ? &roi : nullptr, config);  // labelled is processed in place
    const RegionList want_binary = expected(binary, c.roi ? &roi : nullptr, config);
    ASSERT_EQ(got_mask.bytes, labelled.bytes) << "processed mask";
    EXPECT_EQ(first_difference(got, want), "");
    EXPECT_EQ(first_difference(got, want_binary), "") << "the regions of the binary mask";
    for (std::size_t i = 0; i < got_mask.bytes.size(); ++i)
      ASSERT_EQ(got_mask.bytes[i] == 255, binary.bytes[i] == 255) << "pixel " << i << ": 255-set differs from the binary mask's";
  }
}

class DownscaleParity : public testing::TestWithParam<std::tuple<test::DeviceCase, int>> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

struct DownscaleConfig {
  int width, height, channels, factor;
};
const std::vector<DownscaleConfig>& downscale_configs() {
  static const std::vector<DownscaleConfig> list = {
      {1, 1, 1, 1}, {9, 5, 3, 1}, {640, 480, 1, 4}, {640, 480, 3, 4}, {641, 479, 3, 2},
      {643, 483, 1, 3}, {37, 23, 3, 5}, {100, 50, 1, 8}, {8, 8, 3, 8}, {1281, 721, 3, 7},
  };
  return list;
}

TEST_P(DownscaleParity, EqualsTheReference) {
  const auto& [device_case, index] = GetParam();
  const DownscaleConfig& c = downscale_configs()[std::size_t(index)];
  AQV_OPEN_DEVICE_OR_SKIP(device, device_case);
  const ImageDesc in_desc{c.width, c.height, c.channels, PixelFormat::u8};
  HostImage input(in_desc);
  std::mt19937 rng(static_cast<std::uint32_t>(index));
  for (auto& b : input.bytes) b = std::uint8_t(rng());
  const ImageDesc out_desc = reference::downscaled_desc(in_desc, c.factor);
  HostImage want(out_desc), got(out_desc);
  reference::downscale_area(input.view(), c.factor, want.view());
  auto op = make_downscale(*device, in_desc, c.factor);
  EXPECT_EQ(op->input_desc(), in_desc);
  EXPECT_EQ(op->output_desc(), out_desc);
  auto stream = device->create_stream();
  auto src = device->create_image(in_desc);
  auto dst = device->create_image(out_desc);
  device->upload(*stream, input.view(), *src);
  op->enqueue(*stream, *src, *dst);
  device->download(*stream, *dst, got.view());
  stream->finish();
  EXPECT_EQ(got.bytes, want.bytes);
}

std::string regions_name(const testing::TestParamInfo<std::tuple<test::DeviceCase, int>>& info) {
  return std::get<0>(info.param).label + "_" + configs()[std::size_t(std::get<1>(info.param))].name;
}
std::string min_area_name(const testing::TestParamInfo<std::tuple<test::DeviceCase, int>>& info) {
  return std::get<0>(info.param).label + "_" + min_area_configs()[std::size_t(std::get<1>(info.param))].name;
}
std::string downscale_name(const testing::TestParamInfo<std::tuple<test::DeviceCase, int>>& info) {
  const auto& c = downscale_configs()[std::size_t(std::get<1>(info.param))];
  return std::get<0>(info.param).label + "_" + std::to_string(c.width) + "x" + std::to_string(c.height) + "x" +
         std::to_string(c.channels) + "_by" + std::to_string(c.factor);
}

INSTANTIATE_TEST_SUITE_P(AllDevices, RegionsParity,
                         testing::Combine(testing::ValuesIn(test::device_cases()), testing::Range(0, int(configs().size()))),
                         regions_name);
INSTANTIATE_TEST_SUITE_P(AllDevices, RegionsMaskMinArea,
                         testing::Combine(testing::ValuesIn(test::device_cases()),
                                          testing::Range(0, int(min_area_configs().size()))),
                         min_area_name);
INSTANTIATE_TEST_SUITE_P(AllDevices, RegionsErrors, testing::ValuesIn(test::device_cases()), test::case_name);
INSTANTIATE_TEST_SUITE_P(AllDevices, RegionsShadowLabels, testing::ValuesIn(test::device_cases()), test::case_name);
INSTANTIATE_TEST_SUITE_P(AllDevices, DownscaleParity,
                         testing::Combine(testing::ValuesIn(test::device_cases()),
                                          testing::Range(0, int(downscale_configs().size()))),
                         downscale_name);

}  // namespace
