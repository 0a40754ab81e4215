// Every backend's background model against the reference, frame by frame: masks and the whole model
// state (weights, variances, means) must be identical (docs/numerics.md: the arithmetic is add, subtract,
// multiply and compare only, in a pinned order).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>

#include "aquavis/device.hpp"
#include "aquavis/error.hpp"
#include "aquavis/reference/background.hpp"
#include "support/backends.hpp"
#include "aquavis/ops/background_model.hpp"

using namespace aquavis;

namespace {

// Noise, a drifting gradient, a moving bright square and a global brightness step at frame 40.
HostImage scene_frame(int w, int h, int c, int t) {
  HostImage img(ImageDesc{w, h, c, PixelFormat::u8});
  std::mt19937 rng(std::uint32_t(t * 7919 + w));
  std::normal_distribution<float> noise(0.0f, 4.0f);
  const int sx = (t * 3) % std::max(1, w), sy = (t * 2) % std::max(1, h);
  const float step = t >= 40 ? 35.0f : 0.0f;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < c; ++k) {
        float v = 60.0f + 40.0f * float(k) + 0.2f * float(x + y) + step + noise(rng);
        if (std::abs(x - sx) < w / 8 + 1 && std::abs(y - sy) < h / 8 + 1) v = 230.0f - 20.0f * float(k);
        img.bytes[(std::size_t(y) * w + x) * c + k] = std::uint8_t(std::clamp(v, 0.0f, 255.0f));
      }
  return img;
}

// Shadows: the noisy gradient, and from frame 12 on three squares moving right in three bands: a
// shadow (the background darkened to `shadow_factor`), a deep darkening (0.3: too dark to be a shadow)
// and a colour change (grey: brighter; colour: the channels rotated, a hue change).
constexpr int kShadowFrom = 12;
constexpr float kShadowFactor = 0.7f, kDeepFactor = 0.3f;
enum class Patch { none, shadow, deep, change };

Patch shadow_patch(int w, int h, int t, int x, int y) {
  if (t < kShadowFrom) return Patch::none;
  const int side = std::max(2, std::min(w, h) / 5), sx = (t - kShadowFrom) * 2 % std::max(1, w - side);
  if (x < sx || x >= sx + side) return Patch::none;
  const int band = h / 3;
  for (int b = 0; b < 3; ++b)
    if (y >= b * band + (band - side) / 2 && y < b * band + (band - side) / 2 + side && side <= band)
      return b == 0 ? Patch::shadow : b == 1 ? Patch::deep : Patch::change;
  if (side > band && y < (h + 1) / 2) return Patch::shadow;  // too small for three bands: the shadow alone
  return Patch::none;
}

HostImage shadow_frame(int w, int h, int c, int t) {
  HostImage img(ImageDesc{w, h, c, PixelFormat::u8});
  std::mt19937 rng(std::uint32_t(t * 104729 + w));
  std::normal_distribution<float> noise(0.0f, 3.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float bg[3];
      for (int k = 0; k < c; ++k) bg[k] = 70.0f + 45.0f * float(k) + 0.25f * float(x + y);
      const Patch patch = shadow_patch(w, h, t, x, y);
      for (int k = 0; k < c; ++k) {
        float v = bg[k];
        if (patch == Patch::shadow) v = kShadowFactor * bg[k];
        if (patch == Patch::deep) v = kDeepFactor * bg[k];
        if (patch == Patch::change) v = c == 1 ? 1.5f * bg[k] : bg[(k + 1) % c];
        img.bytes[(std::size_t(y) * w + x) * c + k] = std::uint8_t(std::clamp(v + noise(rng), 0.0f, 255.0f));
      }
    }
  return img;
}

struct Config {
  const char* name;
  int width, height, channels, frames;
  BackgroundParams params;
  int freeze_at = -1;  // learning rate 0 from this frame on
  HostImage (*scene)(int w, int h, int c, int t) = &scene_frame;
};

// The model these scenes were designed around: issue 3's defaults (history 200, T 0.6, sigma_0 15,
// sigma_min 5), pinned so that a change of the defaults does not move the scenes' expectations.
BackgroundParams designed() {
  BackgroundParams p;
  p.history = 200;
  p.background_ratio = 0.6f;
  p.initial_sigma = 15.0f;
  p.min_sigma = 5.0f;
  return p;
}
BackgroundParams gmm(int k, float rate = -1.0f) {
  BackgroundParams p = designed();
  p.components = k;
  p.learning_rate = rate;
  return p;
}
BackgroundParams gbm() {
  BackgroundParams p = designed();
  p.method = BackgroundMethod::gbm;
  return p;
}
BackgroundParams fast_gbm() {
  BackgroundParams p = gbm();
  p.learning_rate = 0.2f;
  p.foreground_rate_factor = 1.0f;
  return p;
}
BackgroundParams shadows(BackgroundParams p, int label, float tau) {
  p.shadows = true;
  p.shadow_label = label;
  p.shadow_tau = tau;
  return p;
}

const std::vector<Config>& configs() {
  static const std::vector<Config> list = {
      {"1x1_gmm4_grey", 1, 1, 1, 60, gmm(4)},
      {"13x7_gmm3_colour", 13, 7, 3, 60, gmm(3)},
      {"160x120_gmm4_grey", 160, 120, 1, 70, gmm(4)},
      {"160x120_gmm5_colour_fixed_rate", 160, 120, 3, 60, gmm(5, 0.02f)},
      {"160x120_gmm4_frozen", 160, 120, 1, 60, gmm(4), 30},
      {"160x120_gbm_grey", 160, 120, 1, 60, gbm()},
      {"97x61_gbm_colour", 97, 61, 3, 60, gbm()},
      {"641x481_gmm4_colour", 641, 481, 3, 45, gmm(4)},
      // Every (K, channels, learning) the CPU backend specialises, on sizes whose last block is partial.
      {"37x29_gmm3_grey", 37, 29, 1, 40, gmm(3)},
      {"37x29_gmm5_grey", 37, 29, 1, 40, gmm(5)},
      {"61x37_gmm4_colour_frozen", 61, 37, 3, 50, gmm(4), 30},
      {"53x31_gbm_colour_frozen", 53, 31, 3, 40, gbm(), 20},
      // Shadows on (shadow_frame): labels 0 and 127, several tau, tails of every block size.
      {"1x1_gmm4_grey_shadows127", 1, 1, 1, 40, shadows(gmm(4), 127, 0.5f), -1, &shadow_frame},
      {"13x7_gmm3_colour_shadows127", 13, 7, 3, 40, shadows(gmm(3), 127, 0.5f), -1, &shadow_frame},
      {"160x120_gmm3_grey_shadows0_tau065", 160, 120, 1, 45, shadows(gmm(3), 0, 0.65f), -1, &shadow_frame},
      {"160x120_gmm4_grey_shadows127", 160, 120, 1, 45, shadows(gmm(4), 127, 0.5f), -1, &shadow_frame},
      {"161x119_gmm4_colour_shadows0", 161, 119, 3, 45, shadows(gmm(4), 0, 0.5f), -1, &shadow_frame},
      {"160x120_gmm4_colour_shadows127_tau075", 160, 120, 3, 45, shadows(gmm(4), 127, 0.75f), -1, &shadow_frame},
      {"163x117_gmm5_colour_fixed_rate_shadows127_tau04", 163, 117, 3, 45, shadows(gmm(5, 0.02f), 127, 0.4f), -1, &shadow_frame},
      {"160x120_gmm5_grey_frozen_shadows127", 160, 120, 1, 40, shadows(gmm(5), 127, 0.6f), 20, &shadow_frame},
      {"160x120_gbm_grey_shadows127", 160, 120, 1, 45, shadows(gbm(), 127, 0.5f), -1, &shadow_frame},
      {"97x61_gbm_colour_shadows127_tau06", 97, 61, 3, 45, shadows(gbm(), 127, 0.6f), -1, &shadow_frame},
      {"97x61_gbm_colour_shadows0", 97, 61, 3, 45, shadows(gbm(), 0, 0.5f), -1, &shadow_frame},
      {"160x120_gbm_grey_frozen_shadows127", 160, 120, 1, 40, shadows(gbm(), 127, 0.5f), 20, &shadow_frame},
      {"321x241_gmm4_colour_shadows127", 321, 241, 3, 30, shadows(gmm(4), 127, 0.5f), -1, &shadow_frame},
      // The CPU backend's shadow specialisations that learn not, colour, on partial last blocks.
      {"61x37_gmm4_colour_frozen_shadows127", 61, 37, 3, 45, shadows(gmm(4), 127, 0.5f), 25, &shadow_frame},
      {"37x29_gmm3_grey_frozen_shadows0", 37, 29, 1, 45, shadows(gmm(3), 0, 0.5f), 25, &shadow_frame},
      {"53x31_gbm_colour_frozen_shadows127", 53, 31, 3, 45, shadows(gbm(), 127, 0.5f), 25, &shadow_frame},
      // Foreground that learns fast (rate 0.2, factor 1): the shadow test sees the updated model or fails.
      {"97x61_gbm_colour_fast_shadows127_tau072", 97, 61, 3, 45, shadows(fast_gbm(), 127, 0.72f), -1, &shadow_frame},
      {"160x120_gbm_grey_fast_shadows127_tau072", 160, 120, 1, 45, shadows(fast_gbm(), 127, 0.72f), -1, &shadow_frame},
  };
  return list;
}

std::string first_difference(const std::vector<float>& got, const std::vector<float>& want, const char* what) {
  if (got.size() != want.size()) return std::string(what) + ": size differs";
  for (std::size_t i = 0; i < got.size(); ++i)
    if (std::memcmp(&got[i], &want[i], sizeof(float)) != 0)
      return std::string(what) + "[" + std::to_string(i) + "] = " + std::to_string(got[i]) + ", reference " +
             std::to_string(want[i]);
  return {};
}

class BackgroundParity : public testing::TestWithParam<std::tuple<test::DeviceCase, int>> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(BackgroundParity, MasksAndStateEqualTheReferenceEveryFrame) {
  const auto& [device_case, index] = GetParam();
  const Config& c = configs()[std::size_t(index)];
  AQV_OPEN_DEVICE_OR_SKIP(device, device_case);
  const ImageDesc desc{c.width, c.height, c.channels, PixelFormat::u8};
  const ImageDesc mask_desc{c.width, c.height, 1, PixelFormat::u8};
  BackgroundParams params = c.params;
  auto want_state = reference::make_background_state(params, desc);
  auto model = make_background_model(*device, params, desc);
  auto frame = device->create_image(desc);
  auto mask = device->create_image(mask_desc);
  auto stream = device->create_stream();
  HostImage want_mask(mask_desc), got_mask(mask_desc);
  for (int t = 0; t < c.frames; ++t) {
    if (t == c.freeze_at) {
      params.learning_rate = 0.0f;
      model->set_learning_rate(0.0f);
    }
    const auto img = c.scene(c.width, c.height, c.channels, t);
    reference::background_update(params, want_state, img.view(), want_mask.view());
    device->upload(*stream, img.view(), *frame);
    model->enqueue(*stream, *frame, *mask);
    device->download(*stream, *mask, got_mask.view());
    stream->finish();
    ASSERT_EQ(got_mask.bytes, want_mask.bytes) << "mask of frame " << t;
  }
  reference::BackgroundState got_state;
  model->enqueue_read_state(*stream, got_state);
  stream->finish();
  EXPECT_EQ(got_state.frames, want_state.frames);
  EXPECT_EQ(model->frames_learned(), want_state.frames);
  EXPECT_EQ(first_difference(got_state.weight, want_state.weight, "weight"), "");
  EXPECT_EQ(first_difference(got_state.variance, want_state.variance, "variance"), "");
  EXPECT_EQ(first_difference(got_state.mean, want_state.mean, "mean"), "");
}

// The shadow scene exercises the rule: the reference labels most of the shadow patch 127 (and never
// the deep darkening or the colour change), tau decides, and the model's state and the foreground do
// not depend on shadows (the mask with shadows off is the mask with shadows on, 127 -> 255).
TEST(BackgroundParityConfigs, TheShadowSceneHasShadowsOnlyWhereTheRuleSays) {
  struct Case {
    const char* name;
    BackgroundParams params;
    int channels;
    // Of the shadow patch's pixels labelled 127, frames kShadowFrom + 2 on (measured: GMM 0.917 -- the
    // trailing columns, darkened for 11 frames, have become background --, GBM 0.98-1; at tau 0.75:
    // 0 and 0.086, the noise lifting a ~ 0.7 above tau).
    double min_share, max_share;
  };
  const Case cases[] = {
      {"gmm3 grey", shadows(gmm(3), 127, 0.5f), 1, 0.8, 1.0},   {"gmm4 grey", shadows(gmm(4), 127, 0.5f), 1, 0.8, 1.0},
      {"gmm5 colour", shadows(gmm(5), 127, 0.5f), 3, 0.8, 1.0}, {"gmm4 colour", shadows(gmm(4), 127, 0.6f), 3, 0.8, 1.0},
      {"gbm grey", shadows(gbm(), 127, 0.5f), 1, 0.8, 1.0},     {"gbm colour", shadows(gbm(), 127, 0.5f), 3, 0.8, 1.0},
      {"gmm4 colour tau 0.75", shadows(gmm(4), 127, 0.75f), 3, 0.0, 0.2},
      {"gbm grey tau 0.75", shadows(gbm(), 127, 0.75f), 1, 0.0, 0.2},
  };
  const int w = 160, h = 120;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const ImageDesc desc{w, h, c.channels, PixelFormat::u8};
    const ImageDesc mask_desc{w, h, 1, PixelFormat::u8};
    BackgroundParams off = c.params;
    off.shadows = false;
    auto state = reference::make_background_state(c.params, desc);
    auto state_off = reference::make_background_state(off, desc);
    HostImage mask(mask_desc), mask_off(mask_desc);
    long long patch = 0, shadow = 0, deep_or_change = 0, wrong = 0, all_shadows = 0;
    for (int t = 0; t < 45; ++t) {
      const auto img = shadow_frame(w, h, c.channels, t);
      reference::background_update(c.params, state, img.view(), mask.view());
      reference::background_update(off, state_off, img.view(), mask_off.view());
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const std::uint8_t on = mask.bytes[std::size_t(y) * w + x], plain = mask_off.bytes[std::size_t(y) * w + x];
          if (plain != (on == 127 ? 255 : on)) ++wrong;
          all_shadows += on == 127;
          const Patch p = shadow_patch(w, h, t, x, y);
          if (t < kShadowFrom + 2) continue;
          if (p == Patch::shadow) {
            ++patch;
            shadow += on == 127;
          }
          if (p == Patch::deep || p == Patch::change) deep_or_change += on == 127;
        }
    }
    EXPECT_EQ(wrong, 0) << "the mask with shadows off differs from the mask with shadows on beyond 127 -> 255";
    EXPECT_EQ(state.weight, state_off.weight);
    EXPECT_EQ(state.variance, state_off.variance);
    EXPECT_EQ(state.mean, state_off.mean);
    ASSERT_GT(patch, 10000);
    const double share = double(shadow) / double(patch);
    EXPECT_GE(share, c.min_share) << shadow << " of " << patch;
    EXPECT_LE(share, c.max_share) << shadow << " of " << patch;
    EXPECT_EQ(deep_or_change, 0) << "the 0.3 darkening and the colour change are not shadows";
    if (c.min_share > 0) {
      EXPECT_GT(all_shadows, 10000);
    }
  }
}

class BackgroundStateTransfer : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(BackgroundStateTransfer, AModelMovesBetweenDevicesThroughItsState) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const Config& c = configs()[2];
  const ImageDesc desc{c.width, c.height, c.channels, PixelFormat::u8};
  auto state = reference::make_background_state(c.params, desc);
  HostImage mask(ImageDesc{c.width, c.height, 1, PixelFormat::u8});
  for (int t = 0; t < 20; ++t) reference::background_update(c.params, state, scene_frame(c.width, c.height, 1, t).view(), mask.view());
  auto model = make_background_model(*device, c.params, desc);
  auto stream = device->create_stream();
  model->write_state(*stream, state);
  reference::BackgroundState back;
  model->enqueue_read_state(*stream, back);
  stream->finish();
  EXPECT_EQ(back.weight, state.weight);
  EXPECT_EQ(back.mean, state.mean);
  EXPECT_EQ(back.frames, state.frames);
  auto wrong = reference::make_background_state(c.params, ImageDesc{c.width + 1, c.height, 1, PixelFormat::u8});
  EXPECT_THROW(model->write_state(*stream, wrong), Error);
}

// A model written mid-run (the CPU backend converts it to its own layout) goes on exactly as the reference.
TEST_P(BackgroundStateTransfer, AWrittenModelGoesOnAsTheReference) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const int w = 97, h = 61, c = 3;  // 5917 pixels: the last block of every lane width is partial
  const BackgroundParams params = gmm(4);
  const ImageDesc desc{w, h, c, PixelFormat::u8}, mask_desc{w, h, 1, PixelFormat::u8};
  auto want = reference::make_background_state(params, desc);
  HostImage want_mask(mask_desc), got_mask(mask_desc);
  for (int t = 0; t < 20; ++t)
    reference::background_update(params, want, scene_frame(w, h, c, t).view(), want_mask.view());
  auto model = make_background_model(*device, params, desc);
  auto frame = device->create_image(desc);
  auto mask = device->create_image(mask_desc);
  auto stream = device->create_stream();
  model->write_state(*stream, want);
  for (int t = 20; t < 40; ++t) {
    const auto img = scene_frame(w, h, c, t);
    reference::background_update(params, want, img.view(), want_mask.view());
    device->upload(*stream, img.view(), *frame);
    model->enqueue(*stream, *frame, *mask);
    device->download(*stream, *mask, got_mask.view());
    stream->finish();
    ASSERT_EQ(got_mask.bytes, want_mask.bytes) << "mask of frame " << t;
  }
  reference::BackgroundState got;
  model->enqueue_read_state(*stream, got);
  stream->finish();
  EXPECT_EQ(got.frames, want.frames);
  EXPECT_EQ(first_difference(got.weight, want.weight, "weight"), "");
  EXPECT_EQ(first_difference(got.variance, want.variance, "variance"), "");
  EXPECT_EQ(first_difference(got.mean, want.mean, "mean"), "");
}

std::string name(const testing::TestParamInfo<std::tuple<test::DeviceCase, int>>& info) {
  return std::get<0>(info.param).label + "_" + configs()[std::size_t(std::get<1>(info.param))].name;
}

INSTANTIATE_TEST_SUITE_P(AllDevices, BackgroundStateTransfer, testing::ValuesIn(test::device_cases()), test::case_name);
INSTANTIATE_TEST_SUITE_P(AllDevices, BackgroundParity,
                         testing::Combine(testing::ValuesIn(test::device_cases()), testing::Range(0, int(configs().size()))),
                         name);

}  // namespace
