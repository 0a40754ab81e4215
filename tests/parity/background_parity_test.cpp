// Every backend's background model against the reference, frame by frame: masks and the whole model
// state (weights, variances, means) must be identical (docs/numerics.md: the arithmetic is add, subtract,
// multiply and compare only, in a pinned order).
#include <gtest/gtest.h>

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

struct Config {
  const char* name;
  int width, height, channels, frames;
  BackgroundParams params;
  int freeze_at = -1;  // learning rate 0 from this frame on
};

BackgroundParams gmm(int k, float rate = -1.0f) {
  BackgroundParams p;
  p.components = k;
  p.learning_rate = rate;
  return p;
}
BackgroundParams gbm() {
  BackgroundParams p;
  p.method = BackgroundMethod::gbm;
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
    const auto img = scene_frame(c.width, c.height, c.channels, t);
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
