// MSRCR step 1: the input bytes (1 or 3 channels, B,G,R, tightly packed rows) become the intensity planes
// I = pixel + 1 (floats, [c][y][x] with rows padded to a multiple of 4 and the row count padded to a
// multiple of 4; padding samples are 1.0). The grey path converts B,G,R with reference::gray_of_bgr's
// integer formula first. One invocation per 4 horizontally adjacent samples (one vec4 store per channel).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "msrcr_abi.h"

layout(local_size_x_id = AQV_MSRCR_SPEC_LOCAL_SIZE) in;
layout(constant_id = AQV_MSRCR_SPEC_CHANNELS) const uint C = 3;   // output channels
layout(constant_id = AQV_MSRCR_SPEC_IN_CHANNELS) const uint IN = 3;  // input channels

layout(push_constant) uniform Push { AQV_MSRCR_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

layout(std430, binding = AQV_MSRCR_BINDING_INPUT) readonly buffer Input { uint in_words[]; };
layout(std430, binding = AQV_MSRCR_BINDING_INTENSITY) writeonly buffer Intensity { vec4 intensity4[]; };

uint item_index() {
  return (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
}

uint in_byte(uint i) { return (in_words[i >> 2] >> ((i & 3u) * 8u)) & 0xffu; }

void main() {
  const uint t = item_index();
  if (t >= pc.items) return;
  const uint quads = pc.padded_width >> 2;
  const uint y = t / quads;
  const uint x0 = 4u * (t - y * quads);
  precise vec4 value[3];
  for (uint c = 0u; c < C; ++c) value[c] = vec4(1.0);
  for (uint k = 0u; k < 4u; ++k) {
    const uint x = x0 + k;
    if (x < pc.width && y < pc.height) {
      const uint i = y * pc.width + x;
      if (C == 1u && IN == 3u) {
        const uint b = in_byte(3u * i), g = in_byte(3u * i + 1u), r = in_byte(3u * i + 2u);
        const uint grey = (29u * b + 150u * g + 77u * r + 128u) >> 8;
        value[0][k] = float(grey + 1u);
      } else {
        for (uint c = 0u; c < C; ++c) value[c][k] = float(in_byte(IN * i + c) + 1u);
      }
    }
  }
  const uint quad = (y * pc.padded_width + x0) >> 2;
  for (uint c = 0u; c < C; ++c) intensity4[c * (pc.plane_size >> 2) + quad] = value[c];
}
