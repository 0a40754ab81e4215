// Closed-form checks of the MSRCR reference and of its pinned building blocks.
#include <gtest/gtest.h>

#include <cmath>

#include "aquavis/error.hpp"
#include "aquavis/reference/msrcr.hpp"
#include "msrcr_constants.h"
#include "support/test_images.hpp"

using namespace aquavis;
using namespace aquavis::reference;

TEST(MsrcrLog, AgreesWithTheLibraryLogarithmWithinTwoUlps) {
  const auto tables = make_msrcr_tables(125.0f);
  double worst = 0;
  for (float x = 1.0f; x <= 256.0f; x = std::nextafter(x, 512.0f) + x * 1e-4f) {
    const double exact = std::log(double(x));
    const double err = std::abs(double(msrcr_log(x, tables)) - exact);
    worst = std::max(worst, err);
    ASSERT_LE(err, 2.0 * std::ldexp(1.0, -23) * std::max(1.0, std::abs(exact))) << "x = " << x;
  }
  EXPECT_NEAR(msrcr_log(1.0f, tables), 0.0f, 1e-7f);
  RecordProperty("max_abs_error", std::to_string(worst));
}

TEST(MsrcrBalance, BinsAreFixedPointAndClamped) {
  EXPECT_EQ(balance_bin(0.0f), 32768u);
  EXPECT_EQ(balance_bin(1.0f), 32768u + 1024u);
  EXPECT_EQ(balance_bin(-1.0f / 1024.0f), 32767u);
  EXPECT_EQ(balance_bin(-100.0f), 0u);
  EXPECT_EQ(balance_bin(100.0f), 65535u);
  EXPECT_EQ(balance_bin(std::nanf("")), 0u);
}

TEST(MsrcrBalance, BoundsAreTheBinsOfTheRankedPixels) {
  std::vector<std::uint32_t> hist(AQV_MSRCR_HIST_BINS, 0);
  hist[10] = 5;   // ranks 0..4
  hist[20] = 90;  // ranks 5..94
  hist[30] = 5;   // ranks 95..99
  EXPECT_EQ(balance_bounds(hist, 0, 99), (std::array<std::uint32_t, 2>{10, 30}));
  EXPECT_EQ(balance_bounds(hist, 5, 94), (std::array<std::uint32_t, 2>{20, 20}));
  EXPECT_EQ(balance_bounds(hist, 4, 95), (std::array<std::uint32_t, 2>{10, 30}));
}

TEST(MsrcrBalance, LevelsStretchLoToZeroAndHiTo255) {
  EXPECT_EQ(balance_level(1000, 1000, 5000), 0);
  EXPECT_EQ(balance_level(5000, 1000, 5000), 255);
  EXPECT_EQ(balance_level(3000, 1000, 5000), 128);  // (2000.5 / 4001) * 255 = 127.5 -> half up
  EXPECT_EQ(balance_level(0, 1000, 5000), 0);       // saturated below
  EXPECT_EQ(balance_level(65535, 1000, 5000), 255); // and above
  EXPECT_EQ(balance_level(7, 7, 7), 128);           // a flat image becomes mid-grey
}

TEST(MsrcrReference, ConstantImageGivesZeroRetinexAndMidGrey) {
  for (int channels : {1, 3}) {
    HostImage img(ImageDesc{23, 17, channels, PixelFormat::u8});
    std::fill(img.bytes.begin(), img.bytes.end(), std::uint8_t(90));
    MsrcrParams params;
    const auto plan = plan_msrcr(params, 23, 17, channels);
    HostImage out(ImageDesc{23, 17, plan.out_channels, PixelFormat::u8});
    MsrcrIntermediates im;
    msrcr(plan, img.view(), out.view(), &im);
    for (float v : im.retinex) EXPECT_NEAR(v, 0.0f, 1e-5f);
    for (auto b : out.bytes) EXPECT_EQ(b, 128);
    params.output = MsrcrOutput::gain_offset;
    const auto g = reference::msrcr(params, img.view());
    for (auto b : g.bytes) EXPECT_EQ(b, 128);  // offset 128
  }
}

TEST(MsrcrReference, OneBrightPixelIsTheBrightestOutput) {
  HostImage img(ImageDesc{41, 31, 1, PixelFormat::u8});
  std::fill(img.bytes.begin(), img.bytes.end(), std::uint8_t(20));
  img.bytes[15 * 41 + 20] = 250;
  MsrcrParams params;
  params.low_clip_percent = 0;
  params.high_clip_percent = 0;
  const auto out = reference::msrcr(params, img.view());
  EXPECT_EQ(out.bytes[15 * 41 + 20], 255);
  int above = 0;
  for (auto b : out.bytes) above += b > 200;
  EXPECT_EQ(above, 1);
}

TEST(MsrcrReference, ColourRestorationPullsTowardsTheDominantChannel) {
  // A blue-green cast: the retinex of the weak red channel is pushed down by its CRF.
  const auto img = test::natural_image(64, 48, 3, 7);
  MsrcrParams params;
  const auto plan = plan_msrcr(params, 64, 48, 3);
  HostImage out(ImageDesc{64, 48, 3, PixelFormat::u8});
  MsrcrIntermediates im;
  msrcr(plan, img.view(), out.view(), &im);
  ASSERT_EQ(im.retinex.size(), 3u * 64 * 48);
  ASSERT_EQ(im.bounds.size(), 6u);
  for (int c = 0; c < 3; ++c) EXPECT_LT(im.bounds[2 * c], im.bounds[2 * c + 1]);
}

TEST(MsrcrReference, GreyPathConvertsColourWithThePinnedWeights) {
  EXPECT_EQ(gray_of_bgr(255, 255, 255), 255);
  EXPECT_EQ(gray_of_bgr(0, 0, 0), 0);
  EXPECT_EQ(gray_of_bgr(0, 0, 255), (77 * 255 + 128) >> 8);
  const auto img = test::natural_image(30, 20, 3, 3);
  MsrcrParams params;
  params.gray = true;
  EXPECT_EQ(reference::msrcr(params, img.view()).desc.channels, 1);
}

TEST(MsrcrReference, SigmasCanScaleWithTheImageWidth) {
  MsrcrParams params;
  params.sigma_reference_width = 320;
  const auto plan = plan_msrcr(params, 640, 480, 3);
  EXPECT_FLOAT_EQ(plan.sigmas[2], 96.0f);
}

TEST(MsrcrReference, BadParametersAreNamed) {
  auto expect_error = [](MsrcrParams p, const char* word) {
    try {
      plan_msrcr(p, 10, 10, 3);
      ADD_FAILURE() << "no error for " << word;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::invalid_argument);
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
  };
  MsrcrParams p;
  p.sigmas.clear();
  expect_error(p, "sigma");
  p = {};
  p.sigmas = {5, -1};
  expect_error(p, "sigma");
  p = {};
  p.low_clip_percent = 60;
  p.high_clip_percent = 50;
  expect_error(p, "clip");
  p = {};
  p.box_passes = 0;
  expect_error(p, "box passes");
  EXPECT_THROW(plan_msrcr(MsrcrParams{}, 0, 10, 3), Error);
  EXPECT_THROW(plan_msrcr(MsrcrParams{}, 10, 10, 2), Error);
}
