// Every backend's FCT frame work (integral image, coarse and fine search, argmax, training features)
// against reference::fct::run_frame: features are int32 and must be equal; scores are sums of products
// in a pinned order (docs/numerics.md) and must be the reference's bits; so must the chosen positions.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "aquavis/device.hpp"
#include "aquavis/error.hpp"
#include "aquavis/reference/fct.hpp"
#include "support/backends.hpp"
#include "support/test_images.hpp"
#include "aquavis/ops/fct_scorer.hpp"

using namespace aquavis;
namespace fct = aquavis::reference::fct;

namespace {

struct Config {
  const char* name;
  int width, height, channels;
  int box_x, box_y, box_w, box_h;  // the training box on frame 0; frame 1 is searched from there
  int shift_x, shift_y;            // frame 1 = frame 0 shifted by this much (the target moved)
  bool white = false;              // an all-255 frame: large exact sums
};

const std::vector<Config>& configs() {
  static const std::vector<Config> list = {
      {"320x240_grey_centre", 320, 240, 1, 140, 100, 40, 30, 3, -2},
      {"320x240_colour_centre", 320, 240, 3, 150, 90, 24, 48, -5, 4},
      {"97x61_grey_corner", 97, 61, 1, 2, 3, 20, 16, 2, 1},      // most samples leave the frame
      {"64x48_colour_big_box", 64, 48, 3, 10, 8, 40, 30, 1, 0},  // few positions fit
      {"641x479_grey_edge", 641, 479, 1, 600, 440, 39, 37, -3, -3},
      {"640x480_white_big_box", 640, 480, 1, 20, 10, 600, 460, 0, 0, true},
  };
  return list;
}

HostImage shifted(const HostImage& src, int sx, int sy) {
  HostImage out(src.desc);
  const int w = src.desc.width, h = src.desc.height, c = src.desc.channels;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int xs = std::clamp(x - sx, 0, w - 1), ys = std::clamp(y - sy, 0, h - 1);
      for (int k = 0; k < c; ++k) out.view().row(y)[x * c + k] = src.view().row(ys)[xs * c + k];
    }
  return out;
}

std::vector<fct::Offset> negatives_for(const FctParams& p, std::uint32_t seed) {
  auto ring = fct::offsets_in_ring(p.negative_inner, p.negative_outer);
  std::mt19937 rng(seed);
  for (std::size_t i = 0; i < ring.size(); ++i) std::swap(ring[i], ring[i + rng() % (ring.size() - i)]);
  ring.resize(std::size_t(p.max_negatives));
  return ring;
}

std::string first_float_difference(const std::vector<float>& got, const std::vector<float>& want, const char* what) {
  if (got.size() != want.size()) return std::string(what) + ": " + std::to_string(got.size()) + " values, reference " + std::to_string(want.size());
  for (std::size_t i = 0; i < got.size(); ++i)
    if (std::memcmp(&got[i], &want[i], sizeof(float)) != 0)
      return std::string(what) + "[" + std::to_string(i) + "] = " + std::to_string(got[i]) + ", reference " + std::to_string(want[i]);
  return {};
}

void expect_equal(const fct::FrameResult& got, const fct::FrameResult& want, const std::string& frame) {
  EXPECT_EQ(got.coarse_best, want.coarse_best) << frame;
  EXPECT_EQ(got.best, want.best) << frame;
  EXPECT_EQ(first_float_difference({got.coarse_score, got.score}, {want.coarse_score, want.score}, "best scores"), "") << frame;
  EXPECT_EQ(first_float_difference(got.coarse_scores, want.coarse_scores, "coarse scores"), "") << frame;
  EXPECT_EQ(first_float_difference(got.fine_scores, want.fine_scores, "fine scores"), "") << frame;
  EXPECT_EQ(got.positive_valid, want.positive_valid) << frame;
  EXPECT_EQ(got.negative_valid, want.negative_valid) << frame;
  EXPECT_EQ(got.positive_features, want.positive_features) << frame;
  EXPECT_EQ(got.negative_features, want.negative_features) << frame;
}

class FctParity : public testing::TestWithParam<std::tuple<test::DeviceCase, int>> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(FctParity, TrainingAndSearchEqualTheReference) {
  const auto& [device_case, index] = GetParam();
  const Config& c = configs()[std::size_t(index)];
  AQV_OPEN_DEVICE_OR_SKIP(device, device_case);
  const FctParams params;
  const fct::FrameSetup setup = fct::make_frame_setup(c.width, c.height, c.box_w, c.box_h, params);
  HostImage frame0 = test::natural_image(c.width, c.height, c.channels, std::uint32_t(index) + 3);
  if (c.white) std::fill(frame0.bytes.begin(), frame0.bytes.end(), std::uint8_t(255));
  const HostImage frame1 = shifted(frame0, c.shift_x, c.shift_y);
  const ImageDesc desc = frame0.desc;

  auto scorer = make_fct_scorer(*device, setup, c.channels);
  auto stream = device->create_stream();
  auto image = device->create_image(desc);

  // Frame 0: train at the box (no search).
  fct::FrameInput train{{c.box_x, c.box_y}, false, negatives_for(params, 1)};
  const fct::FrameResult want0 = fct::run_frame(setup, fct::integral_image(frame0.view()), {}, train);
  device->upload(*stream, frame0.view(), *image);
  scorer->enqueue(*stream, *image, {}, train);
  stream->finish();
  const fct::FrameResult got0 = scorer->collect();
  expect_equal(got0, want0, "frame 0 (training only)");

  fct::Classifier classifier;
  auto valid_rows = [&](const std::vector<std::int32_t>& values, const std::vector<std::uint8_t>& valid) {
    std::vector<std::int32_t> rows;
    for (std::size_t i = 0; i < valid.size(); ++i)
      if (valid[i]) rows.insert(rows.end(), values.begin() + long(i) * setup.bank.count, values.begin() + long(i + 1) * setup.bank.count);
    return rows;
  };
  classifier.update(valid_rows(want0.positive_features, want0.positive_valid),
                    valid_rows(want0.negative_features, want0.negative_valid), setup.bank.count, params.learning_rate);
  const fct::ScoreTerms terms = classifier.terms(params.min_sigma);

  // Frame 1: search from the old position, then the training features at the new one.
  fct::FrameInput search{{c.box_x, c.box_y}, true, negatives_for(params, 2)};
  const fct::FrameResult want1 = fct::run_frame(setup, fct::integral_image(frame1.view()), terms, search);
  device->upload(*stream, frame1.view(), *image);
  scorer->enqueue(*stream, *image, terms, search);
  stream->finish();
  expect_equal(scorer->collect(), want1, "frame 1 (search)");
  const bool interior = c.box_x >= 40 && c.box_y >= 40 && c.box_x + c.box_w + 40 <= c.width && c.box_y + c.box_h + 40 <= c.height;
  if (!c.white && interior) {  // away from the borders, where shifted() repeats edge pixels
    EXPECT_EQ(want1.best, (fct::Position{c.box_x + c.shift_x, c.box_y + c.shift_y})) << "the reference finds the shifted target";
  }
}

class FctErrors : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(FctErrors, WrongFramesAndStartsAreClearErrors) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const fct::FrameSetup setup = fct::make_frame_setup(64, 48, 16, 16, FctParams{});
  EXPECT_THROW(make_fct_scorer(*device, setup, 2), Error);
  auto scorer = make_fct_scorer(*device, setup, 1);
  auto stream = device->create_stream();
  auto wrong = device->create_image(ImageDesc{65, 48, 1, PixelFormat::u8});
  EXPECT_THROW(scorer->enqueue(*stream, *wrong, {}, fct::FrameInput{{0, 0}, false, {}}), Error);
  auto image = device->create_image(ImageDesc{64, 48, 1, PixelFormat::u8});
  EXPECT_THROW(scorer->enqueue(*stream, *image, {}, fct::FrameInput{{60, 0}, false, {}}), Error);  // box leaves the frame
}

std::string name(const testing::TestParamInfo<std::tuple<test::DeviceCase, int>>& info) {
  return std::get<0>(info.param).label + "_" + configs()[std::size_t(std::get<1>(info.param))].name;
}

INSTANTIATE_TEST_SUITE_P(AllDevices, FctParity,
                         testing::Combine(testing::ValuesIn(test::device_cases()), testing::Range(0, int(configs().size()))),
                         name);
INSTANTIATE_TEST_SUITE_P(AllDevices, FctErrors, testing::ValuesIn(test::device_cases()), test::case_name);

}  // namespace
