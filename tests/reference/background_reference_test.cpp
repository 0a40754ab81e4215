// Closed-form behaviour of the GMM and GBM references.
#include <gtest/gtest.h>

#include <algorithm>

#include "aquavis/error.hpp"
#include "aquavis/reference/background.hpp"

using namespace aquavis;
using namespace aquavis::reference;

namespace {

HostImage flat(int w, int h, int c, std::uint8_t v) {
  HostImage img(ImageDesc{w, h, c, PixelFormat::u8});
  std::fill(img.bytes.begin(), img.bytes.end(), v);
  return img;
}

int foreground(const HostImage& mask) {
  return int(std::count(mask.bytes.begin(), mask.bytes.end(), std::uint8_t(255)));
}

BackgroundParams with(BackgroundMethod m) {
  BackgroundParams p;
  p.method = m;
  return p;
}

class BackgroundReference : public testing::TestWithParam<BackgroundMethod> {};

TEST_P(BackgroundReference, AStaticSceneIsBackgroundAndAnIntruderIsForeground) {
  const auto p = with(GetParam());
  auto state = make_background_state(p, ImageDesc{16, 12, 1, PixelFormat::u8});
  HostImage mask(ImageDesc{16, 12, 1, PixelFormat::u8});
  const auto scene = flat(16, 12, 1, 100);
  for (int i = 0; i < 30; ++i) background_update(p, state, scene.view(), mask.view());
  EXPECT_EQ(foreground(mask), 0);
  auto intruder = scene;
  for (int y = 4; y < 8; ++y)
    for (int x = 5; x < 9; ++x) intruder.bytes[std::size_t(y * 16 + x)] = 220;
  background_update(p, state, intruder.view(), mask.view());
  EXPECT_EQ(foreground(mask), 16);
  EXPECT_EQ(mask.bytes[5 * 16 + 6], 255);
  EXPECT_EQ(state.frames, 31);
}

TEST_P(BackgroundReference, ALearningRateOfZeroFreezesTheModel) {
  auto p = with(GetParam());
  auto state = make_background_state(p, ImageDesc{8, 8, 3, PixelFormat::u8});
  HostImage mask(ImageDesc{8, 8, 1, PixelFormat::u8});
  for (int i = 0; i < 10; ++i) background_update(p, state, flat(8, 8, 3, 60).view(), mask.view());
  const auto before = state;
  p.learning_rate = 0.0f;
  for (int i = 0; i < 50; ++i) background_update(p, state, flat(8, 8, 3, 200).view(), mask.view());
  EXPECT_EQ(state.weight, before.weight);
  EXPECT_EQ(state.mean, before.mean);
  EXPECT_EQ(state.variance, before.variance);
  EXPECT_EQ(state.frames, before.frames);
  EXPECT_EQ(foreground(mask), 64);  // the change is never absorbed
}

TEST_P(BackgroundReference, APermanentChangeIsAbsorbed) {
  const auto p = with(GetParam());
  auto state = make_background_state(p, ImageDesc{4, 4, 1, PixelFormat::u8});
  HostImage mask(ImageDesc{4, 4, 1, PixelFormat::u8});
  for (int i = 0; i < 50; ++i) background_update(p, state, flat(4, 4, 1, 50).view(), mask.view());
  int frames_to_absorb = 0;
  for (; frames_to_absorb < 2000 && (frames_to_absorb == 0 || foreground(mask) > 0); ++frames_to_absorb)
    background_update(p, state, flat(4, 4, 1, 150).view(), mask.view());
  EXPECT_LT(frames_to_absorb, 2000);
  EXPECT_GT(frames_to_absorb, 1);
}

INSTANTIATE_TEST_SUITE_P(Methods, BackgroundReference, testing::Values(BackgroundMethod::gmm, BackgroundMethod::gbm),
                         [](const auto& p) { return p.param == BackgroundMethod::gmm ? "gmm" : "gbm"; });

TEST(GmmReference, ComponentsStaySortedByFitnessAndWeightsStayPositive) {
  BackgroundParams p;
  auto state = make_background_state(p, ImageDesc{1, 1, 1, PixelFormat::u8});
  HostImage mask(ImageDesc{1, 1, 1, PixelFormat::u8});
  const std::uint8_t values[] = {10, 10, 200, 10, 120, 200, 10, 10, 60, 10};
  for (int round = 0; round < 20; ++round)
    for (auto v : values) {
      background_update(p, state, flat(1, 1, 1, v).view(), mask.view());
      for (int k = 1; k < state.components; ++k) {
        const double a = double(state.weight[k - 1]) * state.weight[k - 1] * state.variance[k];
        const double b = double(state.weight[k]) * state.weight[k] * state.variance[k - 1];
        EXPECT_GE(a, b * (1 - 1e-6)) << "component " << k;
      }
      for (float w : state.weight) EXPECT_TRUE(w == 0.0f || w >= AQV_GMM_MIN_WEIGHT);
    }
  EXPECT_NEAR(state.mean[0], 10.0f, 3.0f);  // the most frequent value is the fittest component
}

TEST(BackgroundReference, WarmStartLearningRate) {
  BackgroundParams p;
  p.history = 100;
  EXPECT_FLOAT_EQ(background_constants(p, 1, 1).alpha, 1.0f);
  EXPECT_FLOAT_EQ(background_constants(p, 1, 10).alpha, 0.1f);
  EXPECT_FLOAT_EQ(background_constants(p, 1, 1000).alpha, 0.01f);
  p.learning_rate = 0.02f;
  EXPECT_FLOAT_EQ(background_constants(p, 1, 1).alpha, 0.02f);
  EXPECT_FLOAT_EQ(background_constants(p, 3, 1).var0, 3 * 15.0f * 15.0f);
}

TEST(BackgroundReference, BadParametersAndShapesAreNamed) {
  BackgroundParams p;
  p.components = 7;
  EXPECT_THROW(make_background_state(p, ImageDesc{4, 4, 1, PixelFormat::u8}), Error);
  p = {};
  p.background_ratio = 1.5f;
  try {
    validate(p);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("background ratio"), std::string::npos);
  }
  EXPECT_THROW(make_background_state(BackgroundParams{}, ImageDesc{4, 4, 2, PixelFormat::u8}), Error);
  auto state = make_background_state(BackgroundParams{}, ImageDesc{4, 4, 1, PixelFormat::u8});
  HostImage mask(ImageDesc{4, 4, 1, PixelFormat::u8});
  EXPECT_THROW(background_update(BackgroundParams{}, state, flat(5, 4, 1, 0).view(), mask.view()), Error);
}

}  // namespace
