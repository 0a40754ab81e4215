// Every backend's network ops against the reference (docs/numerics.md, "conv2d" and "squeeze-excite"):
// - conv2d (dense, depthwise, pointwise; strides, padding, every activation, residuals, batches):
//   bit-exact on integer-valued data with none / relu / relu6 (all sums below 2^24), within 1e-4 of the
//   largest |output| otherwise;
// - squeeze-excite (hard-sigmoid and sigmoid gates, with and without hard-swish after): within 1e-4 of
//   the largest |output|.
// The shapes include NanoTrack v2's own layers (docs/nano.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "aquavis/device.hpp"
#include "aquavis/error.hpp"
#include "aquavis/ops/conv2d.hpp"
#include "aquavis/ops/squeeze_excite.hpp"
#include "support/backends.hpp"

using namespace aquavis;
using reference::Activation;
using reference::Conv2dPlan;
using reference::SqueezeExcitePlan;

namespace {

constexpr double kTolerance = 1e-4;

std::vector<float> random_values(long long n, std::uint32_t seed, bool integers, float scale = 1.0f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> real(-scale, scale);
  std::uniform_int_distribution<int> whole(-4, 4);
  std::vector<float> v(static_cast<std::size_t>(n));
  for (float& x : v) x = integers ? float(whole(rng)) : real(rng);
  return v;
}

// "" when equal (bit for bit) or within `rel` of the largest |want|; else the worst offender.
std::string compare(const std::vector<float>& got, const std::vector<float>& want, double rel, bool exact) {
  if (got.size() != want.size()) return "size " + std::to_string(got.size()) + " != " + std::to_string(want.size());
  double scale = 0;
  for (float w : want) scale = std::max(scale, double(std::fabs(w)));
  for (std::size_t i = 0; i < got.size(); ++i) {
    const bool ok = exact ? std::memcmp(&got[i], &want[i], sizeof(float)) == 0
                          : std::fabs(double(got[i]) - double(want[i])) <= rel * std::max(scale, 1e-30);
    if (!ok) return "[" + std::to_string(i) + "] = " + std::to_string(got[i]) + ", reference " + std::to_string(want[i]);
  }
  return {};
}

Conv2dPlan conv(int count, int in, int out, int groups, int size, int kernel, int stride, int pad, Activation act,
                bool residual = false) {
  Conv2dPlan p;
  p.count = count;
  p.in_channels = in;
  p.out_channels = out;
  p.groups = groups;
  p.in_height = p.in_width = size;
  p.kernel = kernel;
  p.stride = stride;
  p.pad = pad;
  p.activation = act;
  p.residual = residual;
  return p;
}

struct ConvCase {
  const char* name;
  Conv2dPlan plan;
  bool integers;
};

const std::vector<ConvCase>& conv_cases() {
  static const std::vector<ConvCase> list = [] {
    std::vector<ConvCase> l = {
        // NanoTrack v2's layers (template-sized maps, so that lavapipe runs them in CI time).
        {"stem_3to16_3x3_s2_hard_swish", conv(1, 3, 16, 1, 127, 3, 2, 1, Activation::hard_swish), false},
        {"depthwise_16_3x3_s2_relu", conv(1, 16, 16, 16, 64, 3, 2, 1, Activation::relu), false},
        {"depthwise_96_5x5_s2", conv(1, 96, 96, 96, 16, 5, 2, 2, Activation::none), false},
        {"depthwise_240_5x5_s1", conv(1, 240, 240, 240, 8, 5, 1, 2, Activation::none), false},
        {"pointwise_24to88_relu", conv(1, 24, 88, 1, 16, 1, 1, 0, Activation::relu), false},
        {"pointwise_240to40_residual", conv(1, 240, 40, 1, 8, 1, 1, 0, Activation::none, true), false},
        {"pointwise_96to96_relu6", conv(1, 96, 96, 1, 16, 1, 1, 0, Activation::relu6), false},
        {"pointwise_96to4_exp", conv(1, 96, 4, 1, 16, 1, 1, 0, Activation::exp), false},
        {"pointwise_96to2_sigmoid", conv(1, 96, 2, 1, 16, 1, 1, 0, Activation::sigmoid), false},
        {"pointwise_hard_sigmoid", conv(1, 8, 8, 1, 5, 1, 1, 0, Activation::hard_sigmoid), false},
        // Exact on integers.
        {"dense_exact_3x3_pad1", conv(2, 5, 7, 1, 13, 3, 1, 1, Activation::none), true},
        {"depthwise_exact_5x5_s2_relu", conv(1, 9, 9, 9, 17, 5, 2, 2, Activation::relu), true},
        {"pointwise_exact_relu6_residual", conv(3, 33, 17, 1, 6, 1, 1, 0, Activation::relu6, true), true},
        // Exact at sizes that fill the CPU backend's vector tiles and row blocks (and leave tails).
        {"pointwise_exact_96to96_relu6", conv(1, 96, 96, 1, 16, 1, 1, 0, Activation::relu6), true},
        {"dense_exact_3to16_3x3_s2_relu", conv(1, 3, 16, 1, 67, 3, 2, 1, Activation::relu), true},
        {"depthwise_exact_3x3_s1_32x32", conv(1, 24, 24, 24, 32, 3, 1, 1, Activation::relu6), true},
        {"depthwise_exact_3x3_s2_66x66", conv(1, 8, 8, 8, 66, 3, 2, 1, Activation::none), true},
        // Grouped but not depthwise, 7x7, stride 3 and 4, no padding, odd and 1x1 maps.
        {"grouped_2x3_in_4_groups_exact", conv(1, 8, 12, 4, 11, 3, 1, 1, Activation::none), true},
        {"dense_7x7_s3_pad3", conv(1, 4, 6, 1, 23, 7, 3, 3, Activation::relu), false},
        {"dense_4x4_s4_no_pad", conv(1, 3, 5, 1, 19, 4, 4, 0, Activation::none), false},
        {"pointwise_1x1_map", conv(2, 64, 64, 1, 1, 1, 1, 0, Activation::relu), false},
        {"depthwise_kernel_fills_map", conv(1, 4, 4, 4, 3, 3, 1, 0, Activation::none), false},
        {"depthwise_multiplier_2", conv(1, 3, 6, 3, 9, 3, 2, 1, Activation::hard_swish), false},
    };
    l.push_back({"non_square_map", conv(1, 6, 10, 1, 1, 3, 2, 1, Activation::relu), false});
    l.back().plan.in_height = 21;
    l.back().plan.in_width = 34;
    return l;
  }();
  return list;
}

class Conv2dParity : public testing::TestWithParam<std::tuple<test::DeviceCase, int>> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(Conv2dParity, EqualsTheReference) {
  const auto& [device_case, index] = GetParam();
  const ConvCase& c = conv_cases()[std::size_t(index)];
  const Conv2dPlan& p = c.plan;
  AQV_OPEN_DEVICE_OR_SKIP(device, device_case);
  const std::uint32_t seed = 11 * std::uint32_t(index);
  const std::vector<float> input = random_values(p.input_shape().elements(), seed + 1, c.integers);
  const std::vector<float> weights = random_values(p.weight_shape().elements(), seed + 2, c.integers, 0.5f);
  const std::vector<float> bias = random_values(p.bias_shape().elements(), seed + 3, c.integers, 0.5f);
  const std::vector<float> residual = p.residual ? random_values(p.output_shape().elements(), seed + 4, c.integers) : std::vector<float>{};
  const std::vector<float> want = reference::conv2d(p, input, weights, bias, residual);

  auto op = make_conv2d(*device, p);
  auto stream = device->create_stream();
  auto in = device->create_tensor(p.input_shape()), w = device->create_tensor(p.weight_shape());
  auto b = device->create_tensor(p.bias_shape()), out = device->create_tensor(p.output_shape());
  auto r = p.residual ? device->create_tensor(p.output_shape()) : nullptr;
  device->upload_tensor(*stream, input.data(), *in);
  device->upload_tensor(*stream, weights.data(), *w);
  device->upload_tensor(*stream, bias.data(), *b);
  if (r) device->upload_tensor(*stream, residual.data(), *r);
  std::vector<float> got(want.size(), -1.0f);
  for (int round = 0; round < 2; ++round) {  // a second round reuses every buffer
    op->enqueue(*stream, *in, *w, *b, *out, r.get());
    device->download_tensor(*stream, *out, got.data());
    stream->finish();
    EXPECT_EQ(compare(got, want, kTolerance, c.integers), "") << c.name << " round " << round;
  }
}

SqueezeExcitePlan se(int count, int channels, int hidden, int size, Activation gate, Activation after) {
  SqueezeExcitePlan p;
  p.count = count;
  p.channels = channels;
  p.hidden = hidden;
  p.height = p.width = size;
  p.gate = gate;
  p.after = after;
  return p;
}

struct SeCase {
  const char* name;
  SqueezeExcitePlan plan;
};

const std::vector<SeCase>& se_cases() {
  static const std::vector<SeCase> list = {
      {"backbone_16ch_64x64_hard_sigmoid", se(1, 16, 8, 64, Activation::hard_sigmoid, Activation::none)},
      {"backbone_240ch_8x8_then_hard_swish", se(1, 240, 64, 8, Activation::hard_sigmoid, Activation::hard_swish)},
      {"head_64ch_16x16_sigmoid", se(1, 64, 64, 16, Activation::sigmoid, Activation::none)},
      {"batch3_odd_sizes", se(3, 37, 5, 7, Activation::sigmoid, Activation::relu)},
      {"one_pixel_one_channel", se(1, 1, 1, 1, Activation::hard_sigmoid, Activation::none)},
      {"wide_map_many_channels", se(1, 300, 90, 33, Activation::hard_sigmoid, Activation::hard_swish)},
  };
  return list;
}

class SqueezeExciteParity : public testing::TestWithParam<std::tuple<test::DeviceCase, int>> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(SqueezeExciteParity, EqualsTheReference) {
  const auto& [device_case, index] = GetParam();
  const SeCase& c = se_cases()[std::size_t(index)];
  const SqueezeExcitePlan& p = c.plan;
  AQV_OPEN_DEVICE_OR_SKIP(device, device_case);
  const std::uint32_t seed = 17 * std::uint32_t(index);
  // Inputs centred above 0, as after a ReLU or hard-swish, so that the gates spread over (0, 1).
  std::vector<float> input = random_values(p.input_shape().elements(), seed + 1, false, 3.0f);
  for (float& v : input) v += 1.0f;
  const std::vector<float> fc1 = random_values(p.fc1_shape().elements(), seed + 2, false, 0.5f);
  const std::vector<float> b1 = random_values(p.fc1_bias_shape().elements(), seed + 3, false, 0.5f);
  const std::vector<float> fc2 = random_values(p.fc2_shape().elements(), seed + 4, false, 0.5f);
  const std::vector<float> b2 = random_values(p.fc2_bias_shape().elements(), seed + 5, false, 0.5f);
  const std::vector<float> want = reference::squeeze_excite(p, input, fc1, b1, fc2, b2);

  auto op = make_squeeze_excite(*device, p);
  auto stream = device->create_stream();
  auto in = device->create_tensor(p.input_shape()), out = device->create_tensor(p.output_shape());
  auto w1 = device->create_tensor(p.fc1_shape()), c1 = device->create_tensor(p.fc1_bias_shape());
  auto w2 = device->create_tensor(p.fc2_shape()), c2 = device->create_tensor(p.fc2_bias_shape());
  device->upload_tensor(*stream, input.data(), *in);
  device->upload_tensor(*stream, fc1.data(), *w1);
  device->upload_tensor(*stream, b1.data(), *c1);
  device->upload_tensor(*stream, fc2.data(), *w2);
  device->upload_tensor(*stream, b2.data(), *c2);
  std::vector<float> got(want.size(), -1.0f);
  for (int round = 0; round < 2; ++round) {
    op->enqueue(*stream, *in, *w1, *c1, *w2, *c2, *out);
    device->download_tensor(*stream, *out, got.data());
    stream->finish();
    EXPECT_EQ(compare(got, want, kTolerance, false), "") << c.name << " round " << round;
  }
}

class NnErrors : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(NnErrors, BadPlansAndTensorsAreClearErrors) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  EXPECT_THROW(make_conv2d(*device, conv(1, 6, 4, 4, 8, 3, 1, 1, Activation::none)), Error);  // groups do not divide
  EXPECT_THROW(make_conv2d(*device, conv(1, 4, 4, 1, 8, 9, 1, 1, Activation::none)), Error);  // kernel too large
  EXPECT_THROW(make_conv2d(*device, conv(1, 4, 4, 1, 8, 3, 1, 3, Activation::none)), Error);  // pad >= kernel
  EXPECT_THROW(make_conv2d(*device, conv(1, 4, 4, 1, 2, 5, 1, 1, Activation::none)), Error);  // kernel > padded map
  EXPECT_THROW(make_conv2d(*device, conv(1, 4, 4, 1, 8, 3, 5, 1, Activation::none)), Error);  // stride
  EXPECT_THROW(make_conv2d(*device, conv(1, 4, 4, 1, 8, 3, 1, 1, Activation(42))), Error);
  EXPECT_THROW(make_squeeze_excite(*device, se(1, 0, 4, 8, Activation::sigmoid, Activation::none)), Error);

  const Conv2dPlan p = conv(1, 4, 6, 2, 8, 3, 2, 1, Activation::relu, true);
  auto op = make_conv2d(*device, p);
  auto stream = device->create_stream();
  auto in = device->create_tensor(p.input_shape()), w = device->create_tensor(p.weight_shape());
  auto b = device->create_tensor(p.bias_shape()), out = device->create_tensor(p.output_shape());
  auto r = device->create_tensor(p.output_shape()), wrong = device->create_tensor({1, 4, 8, 7});
  EXPECT_THROW(op->enqueue(*stream, *wrong, *w, *b, *out, r.get()), Error);
  EXPECT_THROW(op->enqueue(*stream, *in, *w, *b, *out, nullptr), Error);  // planned with a residual
  EXPECT_THROW(op->enqueue(*stream, *in, *w, *b, *out, out.get()), Error);  // output aliases the residual
  EXPECT_NO_THROW(op->enqueue(*stream, *in, *w, *b, *out, r.get()));
  stream->finish();
}

TEST(Conv2dReference, AHandComputedLayer) {
  // One 3x3 map, one 2x2 kernel of ones, stride 1, pad 1: each output sums the taps inside the map.
  Conv2dPlan p = conv(1, 1, 1, 1, 3, 2, 1, 1, Activation::none);
  const std::vector<float> in = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  const auto out = reference::conv2d(p, in, {1, 1, 1, 1}, {0.5f});
  ASSERT_EQ(out.size(), 16u);
  EXPECT_EQ(out[0], 1.5f);              // only in[0]
  EXPECT_EQ(out[5], 1 + 2 + 4 + 5 + 0.5f);
  EXPECT_EQ(out[15], 9.5f);             // only in[8]
  p.activation = Activation::relu6;
  EXPECT_EQ(reference::conv2d(p, in, {1, 1, 1, 1}, {0.5f})[5], 6.0f);
}

TEST(ActivationReference, OnnxDefinitions) {
  EXPECT_EQ(reference::activate(Activation::hard_swish, -3.0f), -0.0f);
  EXPECT_EQ(reference::activate(Activation::hard_swish, 3.0f), 3.0f);
  EXPECT_NEAR(reference::activate(Activation::hard_swish, 1.0f), 1.0f * (1.0f / 6 + 0.5f), 1e-7);
  EXPECT_EQ(reference::activate(Activation::hard_sigmoid, -4.0f), 0.0f);
  EXPECT_EQ(reference::activate(Activation::hard_sigmoid, 0.0f), 0.5f);
  EXPECT_NEAR(reference::activate(Activation::sigmoid, 0.0f), 0.5f, 1e-7);
  EXPECT_EQ(reference::activate(Activation::relu6, 7.0f), 6.0f);
  EXPECT_NEAR(reference::activate(Activation::exp, 1.0f), 2.7182817f, 1e-6);
}

TEST(SqueezeExciteReference, GatesEachChannelByItsMean) {
  // Two channels, identity fc layers with zero bias: gate = hard_sigmoid(relu(mean)).
  SqueezeExcitePlan p = se(1, 2, 2, 2, Activation::hard_sigmoid, Activation::none);
  const std::vector<float> in = {3, 3, 3, 3, -1, -1, -1, -1};
  const auto out = reference::squeeze_excite(p, in, {1, 0, 0, 1}, {0, 0}, {1, 0, 0, 1}, {0, 0});
  EXPECT_EQ(out[0], 3.0f * 1.0f);   // hard_sigmoid(3) = 1
  EXPECT_EQ(out[4], -1.0f * 0.5f);  // relu(-1) = 0, hard_sigmoid(0) = 1/2
}

std::string conv_name(const testing::TestParamInfo<std::tuple<test::DeviceCase, int>>& info) {
  return std::get<0>(info.param).label + "_" + conv_cases()[std::size_t(std::get<1>(info.param))].name;
}
std::string se_name(const testing::TestParamInfo<std::tuple<test::DeviceCase, int>>& info) {
  return std::get<0>(info.param).label + "_" + se_cases()[std::size_t(std::get<1>(info.param))].name;
}

INSTANTIATE_TEST_SUITE_P(AllDevices, Conv2dParity,
                         testing::Combine(testing::ValuesIn(test::device_cases()), testing::Range(0, int(conv_cases().size()))),
                         conv_name);
INSTANTIATE_TEST_SUITE_P(AllDevices, SqueezeExciteParity,
                         testing::Combine(testing::ValuesIn(test::device_cases()), testing::Range(0, int(se_cases().size()))),
                         se_name);
INSTANTIATE_TEST_SUITE_P(AllDevices, NnErrors, testing::ValuesIn(test::device_cases()), test::case_name);

}  // namespace
