// Squeeze-excite, first dispatch: the gates of every map (reference::squeeze_excite's mean, hidden and
// gate), into the op's gate buffer [n][c]. One workgroup per map, LOCAL invocations:
//  1. channel sums: LANES invocations per channel, P = LOCAL / LANES channels per round; lane l sums
//     elements l, l + LANES, ... of its channel in order, then lane 0 adds the LANES partial sums in lane
//     order (shared memory) and divides by h x w -- a fixed order, the same every run;
//  2. hidden[j] = relu(fc1[j] . mean + b1[j]), one invocation per hidden unit, channels in order;
//  3. gate[c] = act(fc2[c] . hidden + b2[c]), one invocation per channel, hidden units in order.
// Within the 1e-4 tolerance of the reference (its mean is one sequential sum; GLSL's division and exp
// are within a few ulp).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "squeeze_excite_abi.h"
#include "nn_constants.h"
#include "nn_activate.h"

layout(local_size_x_id = AQV_SE_SPEC_LOCAL_SIZE) in;                       // a power of two
layout(constant_id = AQV_SE_SPEC_LANES) const uint LANES = 1;              // divides the workgroup size
layout(constant_id = AQV_SE_SPEC_GATE) const int GATE = AQV_ACT_HARD_SIGMOID;  // AQV_ACT_*

layout(push_constant) uniform Push { AQV_SE_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

layout(std430, binding = AQV_SE_BINDING_INPUT) readonly buffer Input { float src[]; };
layout(std430, binding = AQV_SE_BINDING_FC1) readonly buffer Fc1 { float fc1[]; };
layout(std430, binding = AQV_SE_BINDING_FC1_BIAS) readonly buffer Fc1Bias { float fc1_bias[]; };
layout(std430, binding = AQV_SE_BINDING_FC2) readonly buffer Fc2 { float fc2[]; };
layout(std430, binding = AQV_SE_BINDING_FC2_BIAS) readonly buffer Fc2Bias { float fc2_bias[]; };
layout(std430, binding = AQV_SE_BINDING_GATES) writeonly buffer Gates { float gates[]; };

shared float mean[AQV_NN_MAX_CHANNELS];
shared float hidden[AQV_NN_MAX_CHANNELS];
shared float partial[gl_WorkGroupSize.x];

void main() {
  const uint n = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
  if (n >= pc.count) return;  // the whole workgroup: no barrier is skipped by part of it
  const uint L = gl_WorkGroupSize.x, P = L / LANES;
  const uint lid = gl_LocalInvocationID.x, lane = lid % LANES, slot = lid / LANES;

  for (uint c0 = 0u; c0 < pc.channels; c0 += P) {
    const uint c = c0 + slot;
    float sum = 0.0;
    if (c < pc.channels) {
      const uint base = (n * pc.channels + c) * pc.plane;
      for (uint i = lane; i < pc.plane; i += LANES) sum += src[base + i];
    }
    partial[lid] = sum;
    barrier();
    if (lane == 0u && c < pc.channels) {
      float total = 0.0;
      for (uint t = 0u; t < LANES; ++t) total += partial[lid + t];
      mean[c] = total / float(pc.plane);
    }
    barrier();
  }

  for (uint j = lid; j < pc.hidden; j += L) {
    float s = 0.0;
    for (uint c = 0u; c < pc.channels; ++c) s += fc1[j * pc.channels + c] * mean[c];
    hidden[j] = aqv_activate(AQV_ACT_RELU, s + fc1_bias[j]);
  }
  barrier();

  for (uint c = lid; c < pc.channels; c += L) {
    float s = 0.0;
    for (uint j = 0u; j < pc.hidden; ++j) s += fc2[c * pc.hidden + j] * hidden[j];
    gates[n * pc.channels + c] = aqv_activate(GATE, s + fc2_bias[c]);
  }
}
