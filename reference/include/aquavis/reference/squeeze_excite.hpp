// Squeeze-and-excite channel gating: MobileNetV3's SE blocks in NanoTrack's backbone and the channel
// attention of its head, and the specification of the squeeze-excite kernels. Tensors are float
// [count][channels][h][w]; the two fully connected layers are [out][in] (ONNX Gemm with transB, or a
// 1x1 Conv, whose [out][in][1][1] is the same layout).
//
//   mean[n][c]   = (sum_{y,x} in[n][c][y][x], in row order from 0) / (h * w)
//   hidden[n][j] = relu(sum_c w1[j][c] * mean[n][c] + b1[j])           (j < hidden)
//   gate[n][c]   = activate(plan.gate, sum_j w2[c][j] * hidden[n][j] + b2[c])
//   out[n][c][y][x] = activate(plan.after, in[n][c][y][x] * gate[n][c])
//
// In float, in the order written. Kernels may reduce the mean and the two sums in any order and use
// their own exp (sigmoid): within 1e-4 of the reference relative to the largest |out| (docs/numerics.md).
#pragma once
#include <vector>

#include "aquavis/reference/activation.hpp"
#include "aquavis/reference/xcorr.hpp"  // TensorShape

namespace aquavis::reference {

struct SqueezeExcitePlan {
  int count = 1, channels = 1, hidden = 1, height = 1, width = 1;
  Activation gate = Activation::hard_sigmoid;  // the gate's activation: hard_sigmoid (MobileNetV3) or sigmoid
  Activation after = Activation::none;         // on the gated values: none or hard_swish in NanoTrack

  TensorShape input_shape() const { return {count, channels, height, width}; }
  TensorShape output_shape() const { return input_shape(); }
  TensorShape fc1_shape() const { return {hidden, channels, 1, 1}; }
  TensorShape fc1_bias_shape() const { return {1, hidden, 1, 1}; }
  TensorShape fc2_shape() const { return {channels, hidden, 1, 1}; }
  TensorShape fc2_bias_shape() const { return {1, channels, 1, 1}; }
};

// Throws Error(invalid_argument) naming the bad field: sizes < 1, more than AQV_NN_MAX_CHANNELS channels
// or hidden units, an unknown activation.
void validate(const SqueezeExcitePlan& plan);

std::vector<float> squeeze_excite(const SqueezeExcitePlan& plan, const std::vector<float>& input,
                                  const std::vector<float>& fc1, const std::vector<float>& fc1_bias,
                                  const std::vector<float>& fc2, const std::vector<float>& fc2_bias);

}  // namespace aquavis::reference
