// Every backend's bilinear remap against the reference, and the reference against cv::remap: the
// reference is the spec (docs/numerics.md, "Rectification"), every backend must equal it byte for byte,
// and it must be within 1 grey level of cv::remap(INTER_LINEAR, BORDER_CONSTANT 0) on the same
// fixed-point maps (measured: equal everywhere). Maps: real rectification maps of a distorted, rotated
// camera (seed 003's calibration), and random maps that reach past every border.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <iostream>
#include <random>

#include "aquavis/device.hpp"
#include "aquavis/error.hpp"
#include "aquavis/ops/remap.hpp"
#include "aquavis/reference/remap.hpp"
#include "rectify_constants.h"
#include "support/backends.hpp"
#include "support/test_images.hpp"

using namespace aquavis;

namespace {

enum class MapKind { rectify, random, shift };

struct Config {
  const char* name;
  int in_width, in_height, out_width, out_height, channels;
  MapKind kind;
};

const std::vector<Config>& configs() {
  static const std::vector<Config> list = {
      {"rectify_640x480x1", 640, 480, 640, 480, 1, MapKind::rectify},
      {"rectify_640x480x3", 640, 480, 640, 480, 3, MapKind::rectify},
      {"rectify_321x241x3", 321, 241, 321, 241, 3, MapKind::rectify},
      {"random_1x1x1", 1, 1, 1, 1, 1, MapKind::random},
      {"random_41x19_to_37x23x1", 41, 19, 37, 23, 1, MapKind::random},
      {"random_41x19_to_37x23x2", 41, 19, 37, 23, 2, MapKind::random},
      {"random_64x48x3", 64, 48, 64, 48, 3, MapKind::random},
      {"random_13x7_to_101x3x4", 13, 7, 101, 3, 4, MapKind::random},
      {"shift_160x120x3", 160, 120, 160, 120, 3, MapKind::shift},
  };
  return list;
}

// The maps as cv::remap takes them (CV_16SC2 + CV_16UC1).
struct CvMaps {
  cv::Mat xy, frac;
};

reference::RemapMaps from_cv(const CvMaps& m) {
  reference::RemapMaps maps;
  maps.width = m.xy.cols;
  maps.height = m.xy.rows;
  for (int y = 0; y < m.xy.rows; ++y)
    for (int x = 0; x < m.xy.cols; ++x) {
      const cv::Vec2s v = m.xy.at<cv::Vec2s>(y, x);
      maps.xy.push_back(v[0]);
      maps.xy.push_back(v[1]);
      maps.frac.push_back(m.frac.at<std::uint16_t>(y, x));
    }
  return maps;
}

CvMaps make_maps(const Config& c, std::uint32_t seed) {
  CvMaps m;
  if (c.kind == MapKind::rectify) {
    // Seed 003's camera at 640 x 480, scaled to the config's size, turned by a small rotation as a
    // rectifying R1 is.
    const double s = c.in_width / 640.0;
    const cv::Mat k = (cv::Mat_<double>(3, 3) << 550.462 * s, 0, 322.891 * s, 0, 552.321 * s, 241.175 * s, 0, 0, 1);
    const cv::Mat d = (cv::Mat_<double>(1, 5) << 0.09891, 0.04458, -0.00065, 0.00217, -0.44803);
    cv::Mat r;
    cv::Rodrigues(cv::Vec3d(0.01, -0.03, 0.005), r);
    const cv::Mat p = (cv::Mat_<double>(3, 4) << 500 * s, 0, 320 * s, 0, 0, 500 * s, 240 * s, 0, 0, 0, 1, 0);
    cv::initUndistortRectifyMap(k, d, r, p, cv::Size(c.out_width, c.out_height), CV_16SC2, m.xy, m.frac);
    return m;
  }
  m.xy.create(c.out_height, c.out_width, CV_16SC2);
  m.frac.create(c.out_height, c.out_width, CV_16UC1);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> fx(-3, c.in_width + 2), fy(-3, c.in_height + 2), ff(0, AQV_REMAP_FRAC_LIMIT - 1);
  for (int y = 0; y < c.out_height; ++y)
    for (int x = 0; x < c.out_width; ++x) {
      if (c.kind == MapKind::random) {
        m.xy.at<cv::Vec2s>(y, x) = cv::Vec2s(std::int16_t(fx(rng)), std::int16_t(fy(rng)));
        m.frac.at<std::uint16_t>(y, x) = std::uint16_t(ff(rng));
      } else {  // (x - 0.5 + 3/32, y + 0.25): every output pixel between four inputs, the edges half outside
        m.xy.at<cv::Vec2s>(y, x) = cv::Vec2s(std::int16_t(x - 1), std::int16_t(y));
        m.frac.at<std::uint16_t>(y, x) = std::uint16_t((8 << AQV_REMAP_INTER_BITS) | 19);
      }
    }
  return m;
}

cv::Mat as_mat(const HostImage& img) {
  return cv::Mat(img.desc.height, img.desc.width, CV_8UC(img.desc.channels), const_cast<std::uint8_t*>(img.bytes.data()));
}

class RemapParity : public testing::TestWithParam<std::tuple<test::DeviceCase, int>> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(RemapParity, EqualsTheReferenceWithinOneLevelOfOpenCV) {
  const auto& [device_case, index] = GetParam();
  const Config& c = configs()[std::size_t(index)];
  AQV_OPEN_DEVICE_OR_SKIP(device, device_case);
  const ImageDesc in_desc{c.in_width, c.in_height, c.channels, PixelFormat::u8};
  const HostImage input = test::natural_image(c.in_width, c.in_height, c.channels, std::uint32_t(index) + 7);
  const CvMaps cv_maps = make_maps(c, std::uint32_t(index));
  const reference::RemapMaps maps = from_cv(cv_maps);
  const ImageDesc out_desc = reference::remapped_desc(in_desc, maps);
  ASSERT_EQ(out_desc, (ImageDesc{c.out_width, c.out_height, c.channels, PixelFormat::u8}));
  HostImage want(out_desc), got(out_desc);
  reference::remap_bilinear(input.view(), maps, want.view());

  cv::Mat opencv;
  cv::remap(as_mat(input), opencv, cv_maps.xy, cv_maps.frac, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  const test::LevelDiff vs_opencv =
      test::level_diff(want.view(), ConstImageView{opencv.data, out_desc, std::size_t(opencv.step)});
  EXPECT_LE(vs_opencv.max_abs, 1) << "reference against cv::remap";
  std::cout << c.name << ": " << vs_opencv.differing << " of " << want.bytes.size() << " samples differ from cv::remap (max "
            << vs_opencv.max_abs << ")\n";

  auto op = make_remap(*device, in_desc, maps);
  EXPECT_EQ(op->input_desc(), in_desc);
  EXPECT_EQ(op->output_desc(), out_desc);
  auto stream = device->create_stream();
  auto src = device->create_image(in_desc);
  auto dst = device->create_image(out_desc);
  // Two frames through one op: the maps stay, nothing of the first frame leaks into the second.
  for (int frame = 0; frame < 2; ++frame) {
    const HostImage frame_input = frame == 0 ? input : test::random_image(c.in_width, c.in_height, c.channels, 99);
    HostImage frame_want(out_desc);
    reference::remap_bilinear(frame_input.view(), maps, frame_want.view());
    device->upload(*stream, frame_input.view(), *src);
    op->enqueue(*stream, *src, *dst);
    device->download(*stream, *dst, got.view());
    stream->finish();
    ASSERT_EQ(got.bytes, frame_want.bytes) << "frame " << frame;
  }
}

class RemapErrors : public testing::TestWithParam<test::DeviceCase> {};

TEST_P(RemapErrors, BadMapsAndImagesAreClearErrors) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  reference::RemapMaps maps;
  maps.width = 4;
  maps.height = 2;
  maps.xy.assign(16, 0);
  maps.frac.assign(8, 0);
  const ImageDesc grey{4, 2, 1, PixelFormat::u8};
  EXPECT_NO_THROW(make_remap(*device, grey, maps));
  auto bad = maps;
  bad.frac[3] = AQV_REMAP_FRAC_LIMIT;
  EXPECT_THROW(make_remap(*device, grey, bad), Error);
  bad = maps;
  bad.xy.pop_back();
  EXPECT_THROW(make_remap(*device, grey, bad), Error);
  EXPECT_THROW(make_remap(*device, ImageDesc{4, 2, 5, PixelFormat::u8}, maps), Error);
  EXPECT_THROW(make_remap(*device, ImageDesc{4, 2, 1, PixelFormat::f32}, maps), Error);
  try {
    make_remap(*device, grey, reference::RemapMaps{});
    ADD_FAILURE() << "empty maps accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("remap"), std::string::npos) << e.what();
  }
  auto op = make_remap(*device, grey, maps);
  auto stream = device->create_stream();
  auto wrong = device->create_image(ImageDesc{4, 2, 3, PixelFormat::u8});
  auto out = device->create_image(op->output_desc());
  EXPECT_THROW(op->enqueue(*stream, *wrong, *out), Error);
}

std::string remap_name(const testing::TestParamInfo<std::tuple<test::DeviceCase, int>>& info) {
  return std::get<0>(info.param).label + "_" + configs()[std::size_t(std::get<1>(info.param))].name;
}

// Lower-case instance names, so that `ctest -R remap` selects the family.
INSTANTIATE_TEST_SUITE_P(remap, RemapParity,
                         testing::Combine(testing::ValuesIn(test::device_cases()), testing::Range(0, int(configs().size()))),
                         remap_name);
INSTANTIATE_TEST_SUITE_P(remap, RemapErrors, testing::ValuesIn(test::device_cases()), test::case_name);

}  // namespace
