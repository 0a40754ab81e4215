// The Rectifier on every device: a synthetic rig (seed 003's camera twice, 12 cm apart, slightly turned)
// rectified once; each pair must be the reference remap of the rig's maps byte for byte (so the same on
// every backend), within 1 grey level of cv::initUndistortRectifyMap + cv::remap, with and without
// debayering first; and inputs that do not fit the rig are clear errors.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "aquavis/error.hpp"
#include "aquavis/rectifier.hpp"
#include "aquavis/reference/debayer.hpp"
#include "aquavis/reference/remap.hpp"
#include "support/backends.hpp"
#include "support/test_images.hpp"

using namespace aquavis;

namespace {

StereoRig synthetic_rig(int w, int h) {
  StereoRig rig;
  rig.width = w;
  rig.height = h;
  rig.k1 = {550.462, 0, 322.891, 0, 552.321, 241.175, 0, 0, 1};
  rig.k2 = {548.0, 0, 318.0, 0, 550.0, 243.0, 0, 0, 1};
  rig.d1 = {0.09891, 0.04458, -0.00065, 0.00217, -0.44803};
  rig.d2 = {0.09, 0.05, 0.0, 0.001, -0.4};
  cv::Mat r;
  cv::Rodrigues(cv::Vec3d(0.004, -0.012, 0.002), r);
  std::copy(r.begin<double>(), r.end<double>(), rig.r.begin());
  rig.t = {-0.12, 0.002, 0.001};
  rectify_rig(rig, 0);
  return rig;
}

cv::Mat as_mat(const HostImage& img) {
  return cv::Mat(img.desc.height, img.desc.width, CV_8UC(img.desc.channels), const_cast<std::uint8_t*>(img.bytes.data()));
}

// What OpenCV gives for one camera of the rig.
cv::Mat opencv_rectified(const StereoRig& rig, int camera, const cv::Mat& image) {
  const auto& k = camera == 0 ? rig.k1 : rig.k2;
  const auto& r = camera == 0 ? rig.r1 : rig.r2;
  const auto& p = camera == 0 ? rig.p1 : rig.p2;
  cv::Mat map1, map2, out;
  cv::initUndistortRectifyMap(cv::Mat(3, 3, CV_64F, const_cast<double*>(k.data())), cv::Mat(camera == 0 ? rig.d1 : rig.d2, true),
                              cv::Mat(3, 3, CV_64F, const_cast<double*>(r.data())), cv::Mat(3, 4, CV_64F, const_cast<double*>(p.data())),
                              image.size(), CV_16SC2, map1, map2);
  cv::remap(image, out, map1, map2, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return out;
}

int max_diff(const HostImage& a, const cv::Mat& b) {
  return test::level_diff(a.view(), ConstImageView{b.data, a.desc, std::size_t(b.step)}).max_abs;
}

class RectifierTest : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(RectifierTest, RectifiesLikeOpenCVOnEveryBackend) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const StereoRig rig = synthetic_rig(320, 240);
  const auto maps = rectification_maps(rig, rig.width, rig.height);
  Rectifier rect(*device, rig);
  for (int channels : {1, 3}) {
    const HostImage left = test::natural_image(320, 240, channels, 11), right = test::natural_image(320, 240, channels, 12);
    auto [l, r] = rect.rectify(left.view(), right.view());
    HostImage want_l(l.desc), want_r(r.desc);
    reference::remap_bilinear(left.view(), maps.first, want_l.view());
    reference::remap_bilinear(right.view(), maps.second, want_r.view());
    EXPECT_EQ(l.bytes, want_l.bytes) << channels << " channels, left";
    EXPECT_EQ(r.bytes, want_r.bytes) << channels << " channels, right";
    EXPECT_LE(max_diff(l, opencv_rectified(rig, 0, as_mat(left))), 1);
    EXPECT_LE(max_diff(r, opencv_rectified(rig, 1, as_mat(right))), 1);
  }
}

TEST_P(RectifierTest, DebayersFirst) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const StereoRig rig = synthetic_rig(160, 120);
  Rectifier rect(*device, rig, RectifierOptions{reference::BayerPattern::gr});
  const HostImage left = test::natural_image(160, 120, 1, 21), right = test::natural_image(160, 120, 1, 22);
  auto [l, r] = rect.rectify(left.view(), right.view());
  ASSERT_EQ(l.desc.channels, 3);
  const HostImage* raw[2] = {&left, &right};
  const HostImage* got[2] = {&l, &r};
  for (int k = 0; k < 2; ++k) {
    cv::Mat bgr;
    cv::cvtColor(as_mat(*raw[k]), bgr, cv::COLOR_BayerGR2BGR);
    EXPECT_LE(max_diff(*got[k], opencv_rectified(rig, k, bgr)), 1) << "camera " << k;
  }
}

TEST_P(RectifierTest, InputsThatDoNotFitAreClearErrors) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  Rectifier rect(*device, synthetic_rig(160, 120));
  const HostImage small = test::natural_image(80, 60, 1, 1), grey = test::natural_image(160, 120, 1, 2),
                  colour = test::natural_image(160, 120, 3, 3);
  EXPECT_THROW(rect.rectify(small.view(), small.view()), Error);
  EXPECT_THROW(rect.rectify(grey.view(), colour.view()), Error);
  try {
    rect.rectify(small.view(), small.view());
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("160x120"), std::string::npos) << e.what();
  }
  // A rig without an image size takes the first pair's.
  StereoRig unsized = synthetic_rig(160, 120);
  unsized.width = unsized.height = 0;
  Rectifier lazy(*device, unsized);
  auto [l, r] = lazy.rectify(grey.view(), grey.view());
  EXPECT_EQ(l.desc, grey.desc);
}

INSTANTIATE_TEST_SUITE_P(rectifier, RectifierTest, testing::ValuesIn(test::device_cases()), test::case_name);

}  // namespace
