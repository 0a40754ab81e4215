/* The activations of the network kernels as one function, valid GLSL and OpenCL C (not C++: C++ has
 * reference::activate in reference/include/aquavis/reference/activation.hpp, which this mirrors term
 * for term; `act` is an AQV_ACT_* id of nn_constants.h). Include nn_constants.h first. */
#ifndef AQUAVIS_NN_ACTIVATE_H
#define AQUAVIS_NN_ACTIVATE_H

float aqv_activate(int act, float x) {
  if (act == AQV_ACT_RELU) return max(x, 0.0f);
  if (act == AQV_ACT_RELU6) return min(max(x, 0.0f), 6.0f);
  if (act == AQV_ACT_HARD_SWISH) return x * clamp(x * AQV_ACT_HARD_SLOPE + 0.5f, 0.0f, 1.0f);
  if (act == AQV_ACT_HARD_SIGMOID) return clamp(x * AQV_ACT_HARD_SLOPE + 0.5f, 0.0f, 1.0f);
  if (act == AQV_ACT_SIGMOID) return 1.0f / (1.0f + exp(-x));
  if (act == AQV_ACT_EXP) return exp(x);
  return x; /* AQV_ACT_NONE */
}

#endif
