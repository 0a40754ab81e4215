// Every backend's bilinear debayering against the reference, and the reference against
// cv::cvtColor(COLOR_Bayer??2BGR), for the four layouts: every backend must equal the reference byte for
// byte, and the reference must be within 1 grey level of OpenCV, checked on the interior and on the
// 1-pixel border separately (docs/numerics.md, "Rectification": both are OpenCV's bytes, measured).
#include <gtest/gtest.h>

#include <iostream>
#include <opencv2/imgproc.hpp>
#include <random>

#include "aquavis/device.hpp"
#include "aquavis/error.hpp"
#include "aquavis/ops/debayer.hpp"
#include "aquavis/reference/debayer.hpp"
#include "support/backends.hpp"
#include "support/test_images.hpp"

using namespace aquavis;
using reference::BayerPattern;

namespace {

struct Size {
  int width, height;
};
const std::vector<Size>& sizes() {
  static const std::vector<Size> list = {{3, 3}, {4, 3}, {3, 5}, {5, 7}, {33, 17}, {640, 480}, {641, 481}, {1283, 7}};
  return list;
}
const BayerPattern patterns[] = {BayerPattern::bg, BayerPattern::gb, BayerPattern::rg, BayerPattern::gr};

int opencv_code(BayerPattern p) {
  switch (p) {
    case BayerPattern::bg: return cv::COLOR_BayerBG2BGR;
    case BayerPattern::gb: return cv::COLOR_BayerGB2BGR;
    case BayerPattern::rg: return cv::COLOR_BayerRG2BGR;
    case BayerPattern::gr: return cv::COLOR_BayerGR2BGR;
  }
  return -1;
}

// A mosaic of a natural-looking colour image: each pixel keeps the channel its layout gives it, so the
// colours are correlated as a real sensor's are; plus a few extreme pixels for the rounding.
HostImage mosaic(int w, int h, BayerPattern p, std::uint32_t seed) {
  const HostImage colour = test::natural_image(w, h, 3, seed);
  const std::uint32_t table = reference::bayer_table(p);
  HostImage m(ImageDesc{w, h, 1, PixelFormat::u8});
  std::mt19937 rng(seed);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int c = int(table >> (2 * (((y & 1) << 1) | (x & 1)))) & 3;
      std::uint8_t v = colour.bytes[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3 + std::size_t(c)];
      if (rng() % 50 == 0) v = rng() % 2 ? 255 : 0;
      m.bytes[std::size_t(y) * std::size_t(w) + std::size_t(x)] = v;
    }
  return m;
}

class DebayerParity : public testing::TestWithParam<std::tuple<test::DeviceCase, int, int>> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(DebayerParity, EqualsTheReferenceWithinOneLevelOfOpenCV) {
  const auto& [device_case, size_index, pattern_index] = GetParam();
  const Size s = sizes()[std::size_t(size_index)];
  const BayerPattern pattern = patterns[pattern_index];
  AQV_OPEN_DEVICE_OR_SKIP(device, device_case);
  const ImageDesc in_desc{s.width, s.height, 1, PixelFormat::u8};
  const HostImage input = mosaic(s.width, s.height, pattern, std::uint32_t(size_index * 4 + pattern_index));
  const ImageDesc out_desc = reference::debayered_desc(in_desc);
  HostImage want(out_desc), got(out_desc);
  reference::debayer_bilinear(input.view(), pattern, want.view());

  cv::Mat opencv;
  cv::cvtColor(cv::Mat(s.height, s.width, CV_8UC1, const_cast<std::uint8_t*>(input.bytes.data())), opencv, opencv_code(pattern));
  int interior = 0, border = 0;
  std::size_t interior_differ = 0, border_differ = 0;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const int d = std::abs(int(want.bytes[(std::size_t(y) * std::size_t(s.width) + std::size_t(x)) * 3 + std::size_t(c)]) -
                               int(opencv.at<cv::Vec3b>(y, x)[c]));
        const bool on_border = x == 0 || y == 0 || x == s.width - 1 || y == s.height - 1;
        (on_border ? border : interior) = std::max(on_border ? border : interior, d);
        (on_border ? border_differ : interior_differ) += d != 0;
      }
  EXPECT_LE(interior, 1) << "interior against cv::cvtColor";
  EXPECT_LE(border, 1) << "border against cv::cvtColor";
  std::cout << s.width << "x" << s.height << " " << reference::to_string(pattern) << ": " << interior_differ
            << " interior and " << border_differ << " border samples differ from cv::cvtColor\n";

  auto op = make_debayer(*device, in_desc, pattern);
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

class DebayerErrors : public testing::TestWithParam<test::DeviceCase> {};

TEST_P(DebayerErrors, BadMosaicsAreClearErrors) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  EXPECT_NO_THROW(make_debayer(*device, ImageDesc{3, 3, 1, PixelFormat::u8}, BayerPattern::gr));
  EXPECT_THROW(make_debayer(*device, ImageDesc{2, 3, 1, PixelFormat::u8}, BayerPattern::bg), Error);
  EXPECT_THROW(make_debayer(*device, ImageDesc{3, 2, 1, PixelFormat::u8}, BayerPattern::bg), Error);
  EXPECT_THROW(make_debayer(*device, ImageDesc{8, 8, 3, PixelFormat::u8}, BayerPattern::bg), Error);
  EXPECT_THROW(make_debayer(*device, ImageDesc{8, 8, 1, PixelFormat::u8}, BayerPattern(7)), Error);
  EXPECT_EQ(reference::parse_bayer_pattern("RG"), BayerPattern::rg);
  EXPECT_EQ(reference::parse_bayer_pattern("rggb"), std::nullopt);
}

std::string debayer_name(const testing::TestParamInfo<std::tuple<test::DeviceCase, int, int>>& info) {
  const Size s = sizes()[std::size_t(std::get<1>(info.param))];
  return std::get<0>(info.param).label + "_" + std::to_string(s.width) + "x" + std::to_string(s.height) + "_" +
         reference::to_string(patterns[std::get<2>(info.param)]);
}

// Lower-case instance names, so that `ctest -R debayer` selects the family.
INSTANTIATE_TEST_SUITE_P(debayer, DebayerParity,
                         testing::Combine(testing::ValuesIn(test::device_cases()), testing::Range(0, int(sizes().size())),
                                          testing::Range(0, 4)),
                         debayer_name);
INSTANTIATE_TEST_SUITE_P(debayer, DebayerErrors, testing::ValuesIn(test::device_cases()), test::case_name);

}  // namespace
