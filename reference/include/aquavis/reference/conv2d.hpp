// Grouped 2-D convolution with bias, activation and an optional residual: the layers of NanoTrack's
// backbone and head (dense 3x3, depthwise 3x3 / 5x5, pointwise 1x1; batch norm already folded into the
// weights by the exporter), and the specification of the conv2d kernels. Tensors are float
// [count][channels][h][w]; weights are ONNX's layout [out][in / groups][k][k].
//
//   sum[n][o][y][x] = sum_{c < in/groups} sum_{i < k} sum_{j < k}
//                       w[o][c][i][j] * in[n][g * in/groups + c][y * stride + i - pad][x * stride + j - pad]
//   (g = o / (out/groups); taps outside the input are zero)
//   out = activate(sum + bias[o]) (+ residual[n][o][y][x] when the plan has one)
//
// The reference sums in the order written, in float from 0. Kernels may sum in any order: they equal the
// reference bit for bit when inputs and weights are integer-valued with every partial sum below 2^24 and
// the activation is none, relu or relu6, and are within 1e-4 of it relative to the largest |out| of the
// tensor otherwise (docs/numerics.md).
#pragma once
#include <vector>

#include "aquavis/reference/activation.hpp"
#include "aquavis/reference/xcorr.hpp"  // TensorShape

namespace aquavis::reference {

struct Conv2dPlan {
  int count = 1;
  int in_channels = 1, out_channels = 1, groups = 1;  // groups divides both; groups = in = out: depthwise
  int in_height = 1, in_width = 1;
  int kernel = 1, stride = 1, pad = 0;  // a square kernel, the same zero padding on every side
  Activation activation = Activation::none;
  bool residual = false;  // adds a tensor of the output's shape after the activation

  int out_height() const { return (in_height + 2 * pad - kernel) / stride + 1; }
  int out_width() const { return (in_width + 2 * pad - kernel) / stride + 1; }
  TensorShape input_shape() const { return {count, in_channels, in_height, in_width}; }
  TensorShape weight_shape() const { return {out_channels, in_channels / groups, kernel, kernel}; }
  TensorShape bias_shape() const { return {1, out_channels, 1, 1}; }
  TensorShape output_shape() const { return {count, out_channels, out_height(), out_width()}; }
};

// Throws Error(invalid_argument) naming the bad field: sizes < 1, groups that do not divide the channels,
// a kernel over AQV_CONV_MAX_KERNEL or larger than the padded input, a stride over AQV_CONV_MAX_STRIDE,
// pad >= kernel, more than AQV_NN_MAX_CHANNELS channels, an unknown activation.
void validate(const Conv2dPlan& plan);

// Sizes as the plan's shapes; `residual` empty unless plan.residual. Returns output_shape() elements.
std::vector<float> conv2d(const Conv2dPlan& plan, const std::vector<float>& input, const std::vector<float>& weights,
                          const std::vector<float>& bias, const std::vector<float>& residual = {});

}  // namespace aquavis::reference
