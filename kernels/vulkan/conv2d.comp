// Grouped 2-D convolution with bias, activation and optional residual (reference::conv2d). One
// invocation per R = 4 x VEC4S consecutive outputs of one output row, for PLANES consecutive output
// channels of one group (VEC4S vec4 accumulators each); invocations are numbered x chunk fastest, then
// row, channel block and map. For every input channel of the group and kernel row it loads the input row
// window the R outputs need ((R - 1) * S + K values, zeros outside the map) into registers once, and
// each tap then costs one weight read and VEC4S vec4 multiply-adds per output channel: one input read
// feeds up to K x PLANES x R / window multiply-adds, one weight read R. The weights are the same for all
// invocations of a block.
// The buffers are read directly (neighbouring invocations read neighbouring windows).
// Summation order, per output: input channel, kernel row, kernel column, from 0 -- the reference's; taps
// outside the map add a zero product, which leaves any sum unchanged. Multiply-adds may be fused: exact
// on integer-valued data with sums below 2^24 (so those outputs equal the reference's bits), within the
// 1e-4 tolerance otherwise; hence no `precise`.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "conv2d_abi.h"
#include "nn_constants.h"
#include "nn_activate.h"

layout(local_size_x_id = AQV_CONV2D_SPEC_LOCAL_SIZE) in;
layout(constant_id = AQV_CONV2D_SPEC_KERNEL) const uint K = 1;                // kernel side
layout(constant_id = AQV_CONV2D_SPEC_STRIDE) const uint S = 1;                // stride
layout(constant_id = AQV_CONV2D_SPEC_ACTIVATION) const int ACT = AQV_ACT_NONE;  // AQV_ACT_*
layout(constant_id = AQV_CONV2D_SPEC_RESIDUAL) const uint HAS_RESIDUAL = 0;   // 1: add the residual
layout(constant_id = AQV_CONV2D_SPEC_PLANES) const uint OB = 1;               // output channels per invocation
layout(constant_id = AQV_CONV2D_SPEC_VEC4S) const uint V = 1;                 // vec4s of outputs along x

const uint R = 4u * V;  // outputs along x
const uint WIN = (R - 1u) * S + K;  // input columns under R outputs
const uint TAPS = K * K;

layout(push_constant) uniform Push { AQV_CONV2D_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

layout(std430, binding = AQV_CONV2D_BINDING_INPUT) readonly buffer Input { float src[]; };
layout(std430, binding = AQV_CONV2D_BINDING_WEIGHTS) readonly buffer Weights { float weights[]; };
layout(std430, binding = AQV_CONV2D_BINDING_BIAS) readonly buffer Bias { float bias[]; };
layout(std430, binding = AQV_CONV2D_BINDING_RESIDUAL) readonly buffer Residual { float residual[]; };
layout(std430, binding = AQV_CONV2D_BINDING_OUTPUT) writeonly buffer Output { float dst[]; };

void main() {
  const uint item = (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
  if (item >= pc.items) return;
  const uint xc = item % pc.chunks_x;
  uint rest = item / pc.chunks_x;
  const uint y = rest % pc.out_h;
  rest /= pc.out_h;
  const uint block = rest % pc.blocks, n = rest / pc.blocks;
  const uint o0 = block * OB;                               // PLANES divides group_out: one group
  const uint first_in = (o0 / pc.group_out) * pc.group_in;  // the group's first input channel
  const uint x0 = xc * R;
  const int in_x0 = int(x0 * S) - pc.pad, in_y0 = int(y * S) - pc.pad;
  const int last_x = int(pc.in_w) - 1;
  const uint in_plane = pc.in_h * pc.in_w;
  const uint w_stride = pc.group_in * TAPS;  // between output channels

  vec4 acc[OB * V];
  for (uint b = 0u; b < OB * V; ++b) acc[b] = vec4(0.0);

  for (uint c = 0u; c < pc.group_in; ++c) {
    const uint in_base = (n * pc.in_channels + first_in + c) * in_plane;
    const uint w_base = o0 * w_stride + c * TAPS;
    for (uint i = 0u; i < K; ++i) {
      const int sy = in_y0 + int(i);
      if (sy < 0 || sy >= int(pc.in_h)) continue;  // a row of zero taps
      const uint row_base = in_base + uint(sy) * pc.in_w;
      float row[WIN];
      for (uint t = 0u; t < WIN; ++t) {
        const int sx = in_x0 + int(t);
        const float v = src[row_base + uint(clamp(sx, 0, last_x))];
        row[t] = (sx >= 0 && sx <= last_x) ? v : 0.0;
      }
      for (uint j = 0u; j < K; ++j) {
        vec4 v[V];
        for (uint u = 0u; u < V; ++u) {
          const uint t = j + 4u * u * S;
          v[u] = vec4(row[t], row[t + S], row[t + 2u * S], row[t + 3u * S]);
        }
        for (uint b = 0u; b < OB; ++b) {
          const float wv = weights[w_base + b * w_stride + i * K + j];
          for (uint u = 0u; u < V; ++u) acc[b * V + u] += wv * v[u];
        }
      }
    }
  }

  const uint out_base = (n * pc.out_channels + o0) * pc.out_h * pc.out_w + y * pc.out_w + x0;
  const uint outputs = min(R, pc.out_w - x0);
  for (uint b = 0u; b < OB; ++b) {
    const float bv = bias[o0 + b];
    const uint at = out_base + b * pc.out_h * pc.out_w;
    for (uint q = 0u; q < outputs; ++q) {
      float v = aqv_activate(ACT, acc[b * V + q / 4u][q % 4u] + bv);
      if (HAS_RESIDUAL != 0u) v += residual[at + q];
      dst[at + q] = v;
    }
  }
}
