/* Squeeze-and-excite channel gating on OpenCL C 1.2: reference::squeeze_excite
 * (reference/squeeze_excite.cpp). Built by host/src/opencl/cl_squeeze_excite.cpp with -cl-std=CL1.2 and:
 *   AQV_VEC              lanes of the vector loads (1 on GPUs)
 *   AQV_SE_GATE, AQV_SE_AFTER  the gate's activation and the one on the gated values (AQV_ACT_*)
 * Tensors are [count][channels][h][w] floats, the fc layers [out][in]. Two kernels on one in-order queue:
 * se_gates writes gate[n][c] into the op's own [count][channels] buffer, se_apply gates the map. The
 * activations are evaluated term for term like reference::activate, with contraction off. */
#pragma OPENCL FP_CONTRACT OFF
#include "nn_constants.h"

#ifndef AQV_VEC
#define AQV_VEC 1
#endif
#ifndef AQV_SE_GATE
#define AQV_SE_GATE AQV_ACT_HARD_SIGMOID
#endif
#ifndef AQV_SE_AFTER
#define AQV_SE_AFTER AQV_ACT_NONE
#endif

#define AQV_CAT_(a, b) a##b
#define AQV_CAT(a, b) AQV_CAT_(a, b)
#if AQV_VEC == 2 || AQV_VEC == 4 || AQV_VEC == 8 || AQV_VEC == 16
typedef AQV_CAT(float, AQV_VEC) floatv;
#define AQV_VLOAD(p) AQV_CAT(vload, AQV_VEC)(0, (p))
#define AQV_VSTORE(v, p) AQV_CAT(vstore, AQV_VEC)((v), 0, (p))
#elif AQV_VEC == 1
typedef float floatv;
#define AQV_VLOAD(p) (*(p))
#define AQV_VSTORE(v, p) (*(p) = (v))
#else
#error "AQV_VEC must be 1, 2, 4, 8 or 16"
#endif

/* reference::activate for an activation id known at build time (the switch folds away). */
#define AQV_DEFINE_ACTIVATE(NAME, T)                                                  \
  inline T NAME(int act, T x) {                                                       \
    const T zero = (T)(0.0f), one = (T)(1.0f), six = (T)(6.0f);                       \
    if (act == AQV_ACT_RELU) return select(x, zero, x < zero);                        \
    if (act == AQV_ACT_RELU6) {                                                       \
      const T m = select(x, zero, x < zero);                                          \
      return select(m, six, six < m);                                                 \
    }                                                                                 \
    if (act == AQV_ACT_HARD_SWISH || act == AQV_ACT_HARD_SIGMOID) {                   \
      const T t = x * (T)(AQV_ACT_HARD_SLOPE) + (T)(0.5f);                            \
      const T c = select(select(t, one, one < t), zero, t < zero);                    \
      return act == AQV_ACT_HARD_SWISH ? x * c : c;                                   \
    }                                                                                 \
    if (act == AQV_ACT_SIGMOID) return one / (one + exp(-x));                         \
    if (act == AQV_ACT_EXP) return exp(x);                                            \
    return x;                                                                         \
  }
AQV_DEFINE_ACTIVATE(aqv_activate1, float)
#if AQV_VEC > 1
AQV_DEFINE_ACTIVATE(aqv_activatev, floatv)
#else
#define aqv_activatev aqv_activate1
#endif

/* One work-group per map n (local_mean: channels + hidden floats of local memory). Work-item l takes
 * channels l, l + L, ...: its mean sums the plane in AQV_VEC-lane vectors (lane sums added in lane order,
 * then the tail), a fixed order; then the hidden units and the gates the same way, one per work-item. */
kernel void se_gates(global const float* input, global const float* fc1, global const float* fc1_bias,
                     global const float* fc2, global const float* fc2_bias, global float* gates, local float* mean,
                     local float* hidden, uint channels, uint hidden_units, uint plane) {
  const uint n = (uint)get_group_id(0), l = (uint)get_local_id(0), L = (uint)get_local_size(0);
  const uint vectors = plane / AQV_VEC;
  for (uint c = l; c < channels; c += L) {
    global const float* p = input + ((size_t)n * channels + c) * plane;
    floatv acc = (floatv)(0.0f);
    for (uint e = 0; e < vectors; ++e) acc += AQV_VLOAD(p + (size_t)e * AQV_VEC);
    float lanes[AQV_VEC];
    AQV_VSTORE(acc, lanes);
    float sum = 0.0f;
    for (int k = 0; k < AQV_VEC; ++k) sum += lanes[k];
    for (uint e = vectors * AQV_VEC; e < plane; ++e) sum += p[e];
    mean[c] = sum / (float)plane;
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  for (uint j = l; j < hidden_units; j += L) {
    global const float* w = fc1 + (size_t)j * channels;
    float sum = 0.0f;
    for (uint c = 0; c < channels; ++c) sum += w[c] * mean[c];
    hidden[j] = aqv_activate1(AQV_ACT_RELU, sum + fc1_bias[j]);
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  for (uint c = l; c < channels; c += L) {
    global const float* w = fc2 + (size_t)c * hidden_units;
    float sum = 0.0f;
    for (uint j = 0; j < hidden_units; ++j) sum += w[j] * hidden[j];
    gates[(size_t)n * channels + c] = aqv_activate1(AQV_SE_GATE, sum + fc2_bias[c]);
  }
}

/* out = after(in * gate[n][c]). Work-item (b, p): vectors b * AQV_SE_UNROLL .. of plane p = n * channels
 * + c (blocks per plane = ceil(plane / (AQV_VEC x AQV_SE_UNROLL))); a plane's last vector lane by lane. */
#ifndef AQV_SE_UNROLL
#define AQV_SE_UNROLL 1
#endif
kernel void se_apply(global const float* input, global const float* gates, global float* out, uint plane, uint planes,
                     uint blocks) {
  const uint b = (uint)get_global_id(0), p = (uint)get_global_id(1);
  if (b >= blocks || p >= planes) return;
  const float gate = gates[p];
  const size_t base = (size_t)p * plane;
  for (int u = 0; u < AQV_SE_UNROLL; ++u) {
    const uint q = (b * AQV_SE_UNROLL + (uint)u) * AQV_VEC;
    if (q + AQV_VEC <= plane) {
      AQV_VSTORE(aqv_activatev(AQV_SE_AFTER, AQV_VLOAD(input + base + q) * (floatv)(gate)), out + base + q);
    } else {
      for (uint e = q; e < plane; ++e) out[base + e] = aqv_activate1(AQV_SE_AFTER, input[base + e] * gate);
    }
  }
}
