// Every backend's Siamese-tracker ops against the reference:
// - cross-correlation (depthwise and up-channel, batched, shared or per-map templates): bit-exact on
//   integer-valued inputs whose sums stay below 2^24, within 1.5e-4 of the largest |output| otherwise;
// - siam features (crop, gradients, orientation cells, grey and colour): within 1e-6 absolute (the
//   integer sums are exact; only the final divisions may differ by a few ulp on Vulkan and OpenCL).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "aquavis/device.hpp"
#include "aquavis/error.hpp"
#include "aquavis/reference/siam_features.hpp"
#include "aquavis/reference/xcorr.hpp"
#include "support/backends.hpp"
#include "support/test_images.hpp"
#include "aquavis/ops/siam_features.hpp"
#include "aquavis/ops/cross_correlation.hpp"

using namespace aquavis;
using reference::XCorrMode;
using reference::XCorrPlan;
namespace siam = aquavis::reference::siam;

namespace {

struct XCorrCase {
  const char* name;
  XCorrPlan plan;
  bool integers;  // integer-valued inputs in [-8, 8]: every sum exact, so the outputs must be equal
};

XCorrPlan plan(XCorrMode mode, int count, int channels, int out_channels, int t, int s, bool shared = false) {
  XCorrPlan p;
  p.mode = mode;
  p.count = count;
  p.channels = channels;
  p.out_channels = out_channels;
  p.template_height = p.template_width = t;
  p.search_height = p.search_width = s;
  p.shared_template = shared;
  return p;
}

// Non-square templates and maps: plan() with its sizes replaced.
XCorrPlan sized(XCorrPlan p, int th, int tw, int sh, int sw) {
  p.template_height = th;
  p.template_width = tw;
  p.search_height = sh;
  p.search_width = sw;
  return p;
}

const std::vector<XCorrCase>& xcorr_cases() {
  static const std::vector<XCorrCase> list = {
      {"depthwise_256ch_5x5_over_29x29", plan(XCorrMode::depthwise, 1, 256, 1, 5, 29), false},
      {"depthwise_256ch_exact", plan(XCorrMode::depthwise, 1, 256, 1, 5, 29), true},
      {"depthwise_batch3_shared", plan(XCorrMode::depthwise, 3, 12, 1, 16, 32, true), false},
      {"depthwise_batch2_own_exact", plan(XCorrMode::depthwise, 2, 7, 1, 3, 11), true},
      {"depthwise_1x1", plan(XCorrMode::depthwise, 1, 1, 1, 1, 1), false},
      {"depthwise_template_fills_search", plan(XCorrMode::depthwise, 1, 5, 1, 9, 9), false},
      {"up_channel_2k_256ch_4x4_over_20x20", plan(XCorrMode::up_channel, 1, 256, 10, 4, 20), false},
      {"up_channel_4k_256ch_4x4_over_20x20", plan(XCorrMode::up_channel, 1, 256, 20, 4, 20), false},
      {"up_channel_siam_30k_12ch_16_over_32", plan(XCorrMode::up_channel, 1, 12, 30, 16, 32), false},
      {"up_channel_batch4_exact", plan(XCorrMode::up_channel, 4, 12, 6, 16, 32), true},
      {"up_channel_batch2_shared", plan(XCorrMode::up_channel, 2, 3, 5, 7, 13, true), false},
      {"up_channel_odd_sizes", plan(XCorrMode::up_channel, 1, 33, 3, 32, 37), false},
      // Outputs wider and taller than one workgroup's tile, non-square templates.
      {"depthwise_many_tiles_non_square_exact", sized(plan(XCorrMode::depthwise, 2, 3, 1, 1, 1), 3, 5, 75, 90), true},
      {"up_channel_many_tiles_non_square", sized(plan(XCorrMode::up_channel, 2, 5, 4, 1, 1, true), 7, 2, 50, 41), false},
      {"up_channel_32x32_template_large_map", plan(XCorrMode::up_channel, 1, 2, 2, 32, 90), false},
  };
  return list;
}

std::vector<float> random_values(long long n, std::uint32_t seed, bool integers) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> real(-1.0f, 1.0f);
  std::uniform_int_distribution<int> whole(-8, 8);
  std::vector<float> v(static_cast<std::size_t>(n));
  for (float& x : v) x = integers ? float(whole(rng)) : real(rng);
  return v;
}

// "" when equal (bit for bit) or within `rel` of the largest |want|; else the first offending index.
std::string compare(const std::vector<float>& got, const std::vector<float>& want, double rel, bool exact) {
  if (got.size() != want.size()) return "size " + std::to_string(got.size()) + " != " + std::to_string(want.size());
  double scale = 0;
  for (float w : want) scale = std::max(scale, double(std::fabs(w)));
  for (std::size_t i = 0; i < got.size(); ++i) {
    const bool ok = exact ? std::memcmp(&got[i], &want[i], sizeof(float)) == 0
                          : std::fabs(double(got[i]) - double(want[i])) <= rel * std::max(scale, 1e-30);
    if (!ok) return "[" + std::to_string(i) + "] = " + std::to_string(got[i]) + ", reference " + std::to_string(want[i]);
  }
  return {};
}

class XCorrParity : public testing::TestWithParam<std::tuple<test::DeviceCase, int>> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(XCorrParity, EqualsTheReference) {
  const auto& [device_case, index] = GetParam();
  const XCorrCase& c = xcorr_cases()[std::size_t(index)];
  AQV_OPEN_DEVICE_OR_SKIP(device, device_case);
  const std::vector<float> templ = random_values(c.plan.template_shape().elements(), 7 + std::uint32_t(index), c.integers);
  const std::vector<float> search = random_values(c.plan.search_shape().elements(), 100 + std::uint32_t(index), c.integers);
  const std::vector<float> want = reference::cross_correlate(c.plan, templ, search);

  auto xcorr = make_xcorr(*device, c.plan);
  auto stream = device->create_stream();
  auto t = device->create_tensor(c.plan.template_shape());
  auto s = device->create_tensor(c.plan.search_shape());
  auto o = device->create_tensor(c.plan.output_shape());
  std::vector<float> got(want.size(), -1.0f);
  for (int round = 0; round < 2; ++round) {  // a second round reuses every buffer
    device->upload_tensor(*stream, templ.data(), *t);
    device->upload_tensor(*stream, search.data(), *s);
    xcorr->enqueue(*stream, *t, *s, *o);
    device->download_tensor(*stream, *o, got.data());
    stream->finish();
    EXPECT_EQ(compare(got, want, 1.5e-4, c.integers), "") << c.name << " round " << round;
  }
}

class XCorrErrors : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(XCorrErrors, BadPlansAndShapesAreClearErrors) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  EXPECT_THROW(make_xcorr(*device, plan(XCorrMode::depthwise, 1, 4, 1, 9, 8)), Error);   // template > search
  EXPECT_THROW(make_xcorr(*device, plan(XCorrMode::depthwise, 0, 4, 1, 3, 8)), Error);   // no maps
  EXPECT_THROW(make_xcorr(*device, plan(XCorrMode::up_channel, 1, 4, 0, 3, 8)), Error);  // no kernels
  EXPECT_THROW(device->create_tensor({1, 0, 3, 3}), Error);
  const XCorrPlan p = plan(XCorrMode::up_channel, 2, 4, 3, 3, 8);
  auto xcorr = make_xcorr(*device, p);
  auto stream = device->create_stream();
  auto t = device->create_tensor(p.template_shape()), s = device->create_tensor(p.search_shape());
  auto o = device->create_tensor(p.output_shape()), wrong = device->create_tensor({2, 4, 8, 7});
  EXPECT_THROW(xcorr->enqueue(*stream, *t, *wrong, *o), Error);
  EXPECT_THROW(xcorr->enqueue(*stream, *s, *s, *o), Error);
  EXPECT_NO_THROW(xcorr->enqueue(*stream, *t, *s, *o));
  stream->finish();
}

struct FeatureCase {
  const char* name;
  int width, height, channels, cells;
  // crops as (cx, cy, w, h) in frame pixels
  std::vector<std::array<double, 4>> crops;
};

const std::vector<FeatureCase>& feature_cases() {
  static const std::vector<FeatureCase> list = {
      {"grey_exemplar_inside", 320, 240, 1, 16, {{160, 120, 96, 96}}},
      {"colour_search_and_five_anchors", 320, 240, 3, 16,
       {{150, 110, 80, 80}, {150, 110, 46, 138}, {150, 110, 57, 113}, {150, 110, 113, 57}, {150, 110, 138, 46}}},
      {"colour_search_32_cells_over_the_border", 640, 360, 3, 32, {{20, 30, 300, 300}}},
      {"grey_crop_outside_the_frame", 97, 61, 1, 4, {{-200, -200, 50, 50}}},
      {"colour_upsampled_small_target", 160, 120, 3, 16, {{80.4, 60.7, 20.3, 17.9}}},
      {"grey_downsampled_whole_frame", 1280, 720, 1, 8, {{640, 360, 1280, 720}, {100, 700, 64, 64}}},
      // Cells per side that do not fill whole 4 x 4-cell tiles; the one-cell minimum.
      {"colour_cells_not_a_multiple_of_four", 200, 150, 3, 6, {{100, 75, 90, 70}, {190, 5, 33, 41}}},
      {"grey_one_cell", 90, 70, 1, 1, {{45, 35, 12, 9}, {0, 0, 3, 3}}},
      {"colour_odd_frame_crop_over_the_bottom_right", 201, 151, 3, 8, {{195.3, 147.8, 61.7, 44.2}, {100.5, 75.5, 201, 151}}},
  };
  return list;
}

class SiamFeatureParity : public testing::TestWithParam<std::tuple<test::DeviceCase, int>> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(SiamFeatureParity, MatchTheReference) {
  const auto& [device_case, index] = GetParam();
  const FeatureCase& c = feature_cases()[std::size_t(index)];
  AQV_OPEN_DEVICE_OR_SKIP(device, device_case);
  const HostImage frame = test::natural_image(c.width, c.height, c.channels, 40 + std::uint32_t(index));
  std::vector<siam::CropWindow> crops;
  for (const auto& r : c.crops) crops.push_back(siam::crop_around(r[0], r[1], r[2], r[3], c.cells));
  const siam::FillColour fill = siam::mean_colour(frame.view());
  const std::vector<float> want = siam::crop_features(frame.view(), crops, fill, c.cells);

  auto features = make_siam_features(*device, frame.desc, c.cells, 8);
  auto stream = device->create_stream();
  auto image = device->create_image(frame.desc);
  auto out = device->create_tensor({int(crops.size()), AQV_SIAM_CHANNELS, c.cells, c.cells});
  std::vector<float> got(want.size(), -1.0f);
  device->upload(*stream, frame.view(), *image);
  features->enqueue(*stream, *image, crops, fill, *out);
  device->download_tensor(*stream, *out, got.data());
  stream->finish();
  double worst = 0;
  std::size_t worst_at = 0;
  for (std::size_t i = 0; i < want.size(); ++i) {
    const double d = std::fabs(double(got[i]) - double(want[i]));
    if (d > worst) worst = d, worst_at = i;
  }
  EXPECT_LE(worst, 1e-6) << c.name << ": value " << worst_at << " is " << got[worst_at] << ", reference " << want[worst_at];
}

TEST_P(XCorrErrors, SiamFeatureMisuseIsAClearError) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const ImageDesc desc{64, 48, 3, PixelFormat::u8};
  EXPECT_THROW(make_siam_features(*device, ImageDesc{64, 48, 2, PixelFormat::u8}, 4, 2), Error);
  EXPECT_THROW(make_siam_features(*device, desc, 0, 2), Error);
  auto features = make_siam_features(*device, desc, 4, 2);
  auto stream = device->create_stream();
  auto image = device->create_image(desc);
  auto small = device->create_tensor({1, AQV_SIAM_CHANNELS, 4, 4});
  const siam::CropWindow crop = siam::crop_around(32, 24, 32, 32, 4);
  EXPECT_THROW(features->enqueue(*stream, *image, {crop, crop}, {0, 0, 0}, *small), Error);      // out too small
  EXPECT_THROW(features->enqueue(*stream, *image, {crop, crop, crop}, {0, 0, 0}, *small), Error);  // > max_crops
  EXPECT_THROW(features->enqueue(*stream, *image, {}, {0, 0, 0}, *small), Error);
  auto grey = device->create_image(ImageDesc{64, 48, 1, PixelFormat::u8});
  EXPECT_THROW(features->enqueue(*stream, *grey, {crop}, {0, 0, 0}, *small), Error);
}

TEST(SiamFeatureReference, OrientationBinsFollowTheGradient) {
  // A vertical edge (dark left, bright right): all gradient energy in bin 0 (horizontal gradient).
  HostImage frame(ImageDesc{64, 64, 1, PixelFormat::u8});
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) frame.view().row(y)[x] = x < 32 ? 20 : 220;
  const auto maps = siam::crop_features(frame.view(), {siam::crop_around(31.5, 31.5, 64, 64, 8)}, {20, 20, 20}, 8);
  const std::size_t plane = 64, edge_cell = 3 * 8 + 4;  // cell (x 4, y 3) holds the edge's right side
  EXPECT_NEAR(maps[0 * plane + edge_cell], 1600.0 / (1600 + AQV_SIAM_GRADIENT_EPS), 1e-6);  // 8 samples x 200
  for (int b = 1; b < AQV_SIAM_ORIENTATIONS; ++b) EXPECT_EQ(maps[std::size_t(b) * plane + edge_cell], 0.0f) << b;
  EXPECT_EQ(maps[0 * plane + 0], 0.0f);  // a flat cell has no gradient energy
  EXPECT_NEAR(maps[AQV_SIAM_GREY_CHANNEL * plane + 0], 20.0 / 255, 1e-6);
  // A horizontal edge puts it in the 90-degree bin (4: [80, 100)).
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) frame.view().row(y)[x] = y < 32 ? 20 : 220;
  const auto rotated = siam::crop_features(frame.view(), {siam::crop_around(31.5, 31.5, 64, 64, 8)}, {20, 20, 20}, 8);
  EXPECT_NEAR(rotated[4 * plane + 4 * 8 + 3], 1600.0 / (1600 + AQV_SIAM_GRADIENT_EPS), 1e-6);
}

TEST(XCorrReference, APeakWhereTheTemplateWasCut) {
  const XCorrPlan p = plan(XCorrMode::depthwise, 1, 1, 1, 3, 9);
  std::vector<float> search = random_values(81, 5, false);
  std::vector<float> templ(9);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) templ[std::size_t(i * 3 + j)] = search[std::size_t((4 + i) * 9 + 2 + j)];
  const auto out = reference::cross_correlate(p, templ, search);
  EXPECT_EQ(std::max_element(out.begin(), out.end()) - out.begin(), 4 * 7 + 2);
}

std::string xcorr_name(const testing::TestParamInfo<std::tuple<test::DeviceCase, int>>& info) {
  return std::get<0>(info.param).label + "_" + xcorr_cases()[std::size_t(std::get<1>(info.param))].name;
}
std::string feature_name(const testing::TestParamInfo<std::tuple<test::DeviceCase, int>>& info) {
  return std::get<0>(info.param).label + "_" + feature_cases()[std::size_t(std::get<1>(info.param))].name;
}

INSTANTIATE_TEST_SUITE_P(AllDevices, XCorrParity,
                         testing::Combine(testing::ValuesIn(test::device_cases()), testing::Range(0, int(xcorr_cases().size()))),
                         xcorr_name);
INSTANTIATE_TEST_SUITE_P(AllDevices, SiamFeatureParity,
                         testing::Combine(testing::ValuesIn(test::device_cases()), testing::Range(0, int(feature_cases().size()))),
                         feature_name);
INSTANTIATE_TEST_SUITE_P(AllDevices, XCorrErrors, testing::ValuesIn(test::device_cases()), test::case_name);

}  // namespace
