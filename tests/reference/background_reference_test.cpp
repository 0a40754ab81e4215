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

// The shadow rule on hand-computed pixels (background.hpp): a = x.mu / mu.mu in [tau, 1] and
// |a mu - x|^2 < d^2 var a^2, in the form without division.
BackgroundConstants shadow_constants(int channels, float tau) {
  BackgroundParams p;
  p.shadows = true;
  p.shadow_tau = tau;
  p.shadow_label = 127;
  return background_constants(p, channels, 100);
}

TEST(ShadowRule, GreyIsAShadowExactlyWhenTauIsAtMostXOverMuAtMostOne) {
  const BackgroundConstants k = shadow_constants(1, 0.5f);
  const float mu = 100.0f, var = 25.0f;
  auto shadow = [&](float x) { return shadow_of(&mu, 1, var, &x, k); };
  EXPECT_TRUE(shadow(50.0f));   // a = tau
  EXPECT_TRUE(shadow(70.0f));
  EXPECT_TRUE(shadow(100.0f));  // a = 1: the background itself (the foreground test decides before)
  EXPECT_FALSE(shadow(49.0f));  // darker than tau
  EXPECT_FALSE(shadow(30.0f));
  EXPECT_FALSE(shadow(101.0f));  // brighter
  EXPECT_FALSE(shadow(0.0f));
  const float black = 0.0f;
  EXPECT_FALSE(shadow_of(&black, 1, var, &mu, k));  // mu = 0: no brightness ratio
  const BackgroundConstants k8 = shadow_constants(1, 0.8f);
  const float x = 70.0f;
  EXPECT_FALSE(shadow_of(&mu, 1, var, &x, k8));
}

TEST(ShadowRule, AScaledCopyOfTheColourMeanIsAShadowAndAHueChangeIsNot) {
  const BackgroundConstants k = shadow_constants(3, 0.5f);
  const float mu[3] = {80.0f, 120.0f, 160.0f}, var = 75.0f;  // planes of one pixel: stride 1
  const float scaled[3] = {56.0f, 84.0f, 112.0f};              // 0.7 mu
  EXPECT_TRUE(shadow_of(mu, 1, var, scaled, k));
  const float noisy[3] = {58.0f, 82.0f, 113.0f};  // |a mu - x|^2 ~ 8.6 < 6.25 * 75 * a^2 ~ 230
  EXPECT_TRUE(shadow_of(mu, 1, var, noisy, k));
  const float hue[3] = {112.0f, 84.0f, 56.0f};  // a = 0.60 but |a mu - x|^2 ~ 5840
  EXPECT_FALSE(shadow_of(mu, 1, var, hue, k));
  const float deep[3] = {24.0f, 36.0f, 48.0f};  // 0.3 mu
  EXPECT_FALSE(shadow_of(mu, 1, var, deep, k));
  const float bright[3] = {88.0f, 132.0f, 176.0f};  // 1.1 mu
  EXPECT_FALSE(shadow_of(mu, 1, var, bright, k));
}

class ShadowReference : public testing::TestWithParam<BackgroundMethod> {};

TEST_P(ShadowReference, ADarkenedBackgroundIsLabelledAndTheModelIsTheSameWithoutShadows) {
  for (int channels : {1, 3}) {
    auto p = with(GetParam());
    p.shadows = true;
    p.shadow_label = 127;
    auto off = p;
    off.shadows = false;
    const ImageDesc desc{8, 4, channels, PixelFormat::u8};
    auto state = make_background_state(p, desc), state_off = make_background_state(off, desc);
    HostImage mask(ImageDesc{8, 4, 1, PixelFormat::u8}), mask_off = mask;
    HostImage scene(desc);
    for (std::size_t i = 0; i < scene.bytes.size(); ++i) scene.bytes[i] = std::uint8_t(90 + 40 * int(i % std::size_t(channels)));
    for (int t = 0; t < 30; ++t) {
      background_update(p, state, scene.view(), mask.view());
      background_update(off, state_off, scene.view(), mask_off.view());
    }
    EXPECT_EQ(foreground(mask), 0);
    HostImage next = scene;
    for (int x = 0; x < 8; ++x)
      for (int c = 0; c < channels; ++c) {
        std::uint8_t& v0 = next.bytes[std::size_t(x * channels + c)];  // row 0: a shadow (0.7)
        v0 = std::uint8_t(0.7 * v0);
        std::uint8_t& v1 = next.bytes[std::size_t((8 + x) * channels + c)];  // row 1: too dark (0.3)
        v1 = std::uint8_t(0.3 * v1);
        std::uint8_t& v2 = next.bytes[std::size_t((16 + x) * channels + c)];  // row 2: brighter (1.6)
        v2 = std::uint8_t(std::min(255.0, 1.6 * v2));
      }
    background_update(p, state, next.view(), mask.view());
    background_update(off, state_off, next.view(), mask_off.view());
    for (int x = 0; x < 8; ++x) {
      EXPECT_EQ(mask.bytes[std::size_t(x)], 127) << channels << " channels, x " << x;
      EXPECT_EQ(mask.bytes[std::size_t(8 + x)], 255);
      EXPECT_EQ(mask.bytes[std::size_t(16 + x)], 255);
      EXPECT_EQ(mask.bytes[std::size_t(24 + x)], 0);
      EXPECT_EQ(mask_off.bytes[std::size_t(x)], 255);
    }
    EXPECT_EQ(state.weight, state_off.weight);
    EXPECT_EQ(state.variance, state_off.variance);
    EXPECT_EQ(state.mean, state_off.mean);
    p.shadow_label = 0;  // shadows as background
    background_update(p, state, next.view(), mask.view());
    EXPECT_EQ(mask.bytes[0], 0);
    EXPECT_EQ(mask.bytes[8], 255);
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, ShadowReference, testing::Values(BackgroundMethod::gmm, BackgroundMethod::gbm),
                         [](const auto& p) { return p.param == BackgroundMethod::gmm ? "gmm" : "gbm"; });

TEST(ShadowReference, BadShadowParametersAreNamed) {
  auto message = [](const BackgroundParams& p) -> std::string {
    try {
      validate(p);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::invalid_argument);
      return e.what();
    }
    return "";
  };
  for (float tau : {0.0f, 1.0f, -0.5f, 1.5f}) {
    BackgroundParams p;
    p.shadow_tau = tau;
    EXPECT_NE(message(p).find("shadow tau must be in (0, 1)"), std::string::npos) << tau << ": " << message(p);
  }
  for (int label : {1, 126, 128, 255, -1}) {
    BackgroundParams p;
    p.shadow_label = label;
    EXPECT_NE(message(p).find("shadow label must be 0 or 127"), std::string::npos) << label << ": " << message(p);
  }
  BackgroundParams p;
  p.shadows = true;
  p.shadow_tau = 0.99f;
  p.shadow_label = 127;
  EXPECT_EQ(message(p), "");
  p.shadow_label = 0;
  p.shadow_tau = 1e-3f;
  EXPECT_EQ(message(p), "");
}

}  // namespace
