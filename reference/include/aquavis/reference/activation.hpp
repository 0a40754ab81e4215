// The activations of the network kernels (kernels/common/nn_constants.h): what a convolution applies to
// its sum + bias and squeeze-excite to its gate and its gated values. One scalar function, the
// specification the GLSL and OpenCL C kernels mirror term for term.
#pragma once
#include <algorithm>
#include <cmath>
#include <string_view>

#include "nn_constants.h"

namespace aquavis::reference {

enum class Activation : int {
  none = AQV_ACT_NONE,
  relu = AQV_ACT_RELU,
  relu6 = AQV_ACT_RELU6,
  hard_swish = AQV_ACT_HARD_SWISH,
  hard_sigmoid = AQV_ACT_HARD_SIGMOID,
  sigmoid = AQV_ACT_SIGMOID,
  exp = AQV_ACT_EXP,
};

std::string_view to_string(Activation a);  // "none", "relu", ...
bool valid(Activation a);

// In float, in this order. hard_* use x * AQV_ACT_HARD_SLOPE + 0.5 (ONNX's alpha x + beta); sigmoid and
// exp go through std::exp, which the kernels' exp matches within a few ulp (hence the tolerance of
// docs/numerics.md for those two).
inline float activate(Activation a, float x) {
  switch (a) {
    case Activation::none: return x;
    case Activation::relu: return std::max(x, 0.0f);
    case Activation::relu6: return std::min(std::max(x, 0.0f), 6.0f);
    case Activation::hard_swish: return x * std::clamp(x * AQV_ACT_HARD_SLOPE + 0.5f, 0.0f, 1.0f);
    case Activation::hard_sigmoid: return std::clamp(x * AQV_ACT_HARD_SLOPE + 0.5f, 0.0f, 1.0f);
    case Activation::sigmoid: return 1.0f / (1.0f + std::exp(-x));
    case Activation::exp: return std::exp(x);
  }
  return x;
}

}  // namespace aquavis::reference
