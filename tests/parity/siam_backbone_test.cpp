// The trained-weights path of the siam tracker: a tiny ONNX backbone with known weights (written by
// tests/siam/make_tiny_backbone.py through Debian's python3-onnx) run by OpenCV DNN, its maps uploaded
// and correlated on each backend, checked against a direct computation of the same convolution and
// reference::cross_correlate; then the tracker on that backbone follows a moving target.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "aquavis/error.hpp"
#include "aquavis/reference/xcorr.hpp"
#include "aquavis/siam_backbone.hpp"
#include "aquavis/tracker.hpp"
#include "support/backends.hpp"
#include "support/test_images.hpp"
#include "aquavis/ops/cross_correlation.hpp"

using namespace aquavis;
namespace fs = std::filesystem;

namespace {

// The model for `channels`-channel crops, written once per test binary run.
fs::path tiny_backbone(int channels) {
  const fs::path path = fs::temp_directory_path() / ("aquavis_tiny_backbone_" + std::to_string(::getpid()) + "_" + std::to_string(channels) + ".onnx");
  if (!fs::exists(path)) {
    const std::string cmd = std::string(AQUAVIS_PYTHON) + " " + AQUAVIS_TINY_BACKBONE_SCRIPT + " " + path.string() + " " + std::to_string(channels);
    if (std::system(cmd.c_str()) != 0 || !fs::exists(path))
      ADD_FAILURE() << "could not write the test model with `" << cmd << "`: Debian's python3-onnx is needed (scripts/install-deps.sh)";
  }
  return path;
}

// The tiny backbone computed directly: 8x8 stride-8 convolution with the script's weights, then ReLU.
FeatureMaps direct_backbone(const HostImage& crop) {
  const int C = crop.desc.channels, s = crop.desc.width / 8;
  const float bias[4] = {0.1f, -0.2f, 0.3f, 30.0f};
  FeatureMaps f{4, s, s, std::vector<float>(std::size_t(4 * s * s))};
  for (int o = 0; o < 4; ++o)
    for (int y = 0; y < s; ++y)
      for (int x = 0; x < s; ++x) {
        double acc = bias[o];
        for (int c = 0; c < C; ++c)
          for (int i = 0; i < 8; ++i)
            for (int j = 0; j < 8; ++j) {
              const double w = (o == 3 ? -1.0 : 1.0) * double(((o + 1) * (c + 2) * (i * 8 + j)) % 7 - 2) / 1000.0;
              acc += w * crop.view().row(y * 8 + i)[(x * 8 + j) * C + c];
            }
        f.values[std::size_t((o * s + y) * s + x)] = float(std::max(acc, 0.0));
      }
  return f;
}

double max_abs_diff(const std::vector<float>& a, const std::vector<float>& b, double* scale) {
  double d = 0, m = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::fabs(double(a[i]) - double(b[i]))), m = std::max(m, std::fabs(double(b[i])));
  *scale = m;
  return d;
}

TEST(SiamBackbone, FeaturesEqualTheDirectConvolution) {
  for (int channels : {1, 3}) {
    OnnxBackbone backbone(tiny_backbone(channels));
    const HostImage crop = test::natural_image(128, 128, channels, 9);
    const FeatureMaps got = backbone.features(crop.view()), want = direct_backbone(crop);
    ASSERT_EQ(got.channels, 4);
    ASSERT_EQ(got.height, 16);
    ASSERT_EQ(got.width, 16);
    double scale = 0;
    const double diff = max_abs_diff(got.values, want.values, &scale);
    EXPECT_LE(diff, 1e-5 * scale) << channels << " channels";
    EXPECT_GT(scale, 1.0) << "the test model's maps should not vanish under its ReLU";
  }
}

TEST(SiamBackbone, MissingAndMalformedModelsAreClearErrors) {
  const fs::path missing = fs::temp_directory_path() / "aquavis_no_such_backbone.onnx";
  fs::remove(missing);
  try {
    OnnxBackbone b(missing);
    FAIL() << "a missing model loaded";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::io);
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  const fs::path garbage = fs::temp_directory_path() / ("aquavis_garbage_" + std::to_string(::getpid()) + ".onnx");
  std::ofstream(garbage) << "this is not a protobuf";
  EXPECT_THROW(OnnxBackbone b(garbage), Error);
  fs::remove(garbage);
}

class SiamBackbonePath : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(SiamBackbonePath, DeviceCorrelationOfBackboneMapsEqualsTheDirectComputation) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  OnnxBackbone backbone(tiny_backbone(3));
  const HostImage frame = test::natural_image(320, 240, 3, 21);
  const reference::siam::FillColour fill = reference::siam::mean_colour(frame.view());
  const HostImage exemplar = crop_pixels(frame.view(), reference::siam::crop_around(150, 120, 70, 70, 16), fill, 128);
  const HostImage search = crop_pixels(frame.view(), reference::siam::crop_around(155, 118, 140, 140, 32), fill, 256);
  const FeatureMaps z = backbone.features(exemplar.view()), x = backbone.features(search.view());

  reference::XCorrPlan plan;
  plan.mode = reference::XCorrMode::up_channel;
  plan.channels = 4;
  plan.out_channels = 1;
  plan.template_height = plan.template_width = 16;
  plan.search_height = plan.search_width = 32;
  const std::vector<float> want = reference::cross_correlate(plan, direct_backbone(exemplar).values, direct_backbone(search).values);

  auto xcorr = make_xcorr(*device, plan);
  auto stream = device->create_stream();
  auto t = device->create_tensor(plan.template_shape()), s = device->create_tensor(plan.search_shape());
  auto o = device->create_tensor(plan.output_shape());
  std::vector<float> got(want.size());
  device->upload_tensor(*stream, z.values.data(), *t);
  device->upload_tensor(*stream, x.values.data(), *s);
  xcorr->enqueue(*stream, *t, *s, *o);
  device->download_tensor(*stream, *o, got.data());
  stream->finish();
  double scale = 0;
  const double diff = max_abs_diff(got, want, &scale);
  EXPECT_LE(diff, 1e-5 * scale);
  EXPECT_GT(scale, 1.0);
}

TEST_P(SiamBackbonePath, TrackerOnTheBackboneFollowsAMovingTarget) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  SiamParams params;
  params.backbone_onnx = tiny_backbone(3).string();
  auto tracker = make_siam_tracker(*device, params);
  const HostImage background = test::natural_image(320, 240, 3, 5), target = test::natural_image(40, 40, 3, 77);
  auto frame_at = [&](int x, int y) {
    HostImage f = background;
    for (int r = 0; r < 40; ++r)
      for (int c = 0; c < 40 * 3; ++c) f.view().row(y + r)[x * 3 + c] = target.view().row(r)[c];
    return f;
  };
  tracker->init(frame_at(100, 90).view(), Box{100, 90, 40, 40});
  double iou_sum = 0;
  const int frames = 20;
  for (int i = 1; i <= frames; ++i) {
    const int x = 100 + 3 * i, y = 90 + i;
    const TrackResult r = tracker->update(frame_at(x, y).view());
    iou_sum += iou(r.box, Box{double(x), double(y), 40, 40});
  }
  EXPECT_GT(iou_sum / frames, 0.6);
}

INSTANTIATE_TEST_SUITE_P(AllDevices, SiamBackbonePath, testing::ValuesIn(test::device_cases()), test::case_name);

}  // namespace
