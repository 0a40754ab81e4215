// Area downscaling by an integer factor f, byte for byte reference::downscale_area: each output sample
// is the rounded mean (sum + f*f/2) / (f*f) of its f x f input block, channel by channel, in integers.
// One invocation per uint32 word (4 bytes) of the tightly packed u8 output (C channels interleaved), so
// that every word has one writer; the input is read as uint words.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "downscale_abi.h"

layout(local_size_x_id = AQV_DOWNSCALE_SPEC_LOCAL_SIZE) in;
layout(constant_id = AQV_DOWNSCALE_SPEC_CHANNELS) const uint C = 1;  // channels

layout(push_constant) uniform Push { AQV_DOWNSCALE_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

layout(std430, binding = AQV_DOWNSCALE_BINDING_INPUT) readonly buffer Input { uint in_words[]; };
layout(std430, binding = AQV_DOWNSCALE_BINDING_OUTPUT) writeonly buffer Output { uint out_words[]; };

uint item_index() {
  return (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
}

uint in_byte(uint i) { return (in_words[i >> 2] >> ((i & 3u) * 8u)) & 0xffu; }

void main() {
  const uint w = item_index();
  if (w >= pc.items) return;
  const uint f = pc.factor, count = f * f;
  // Byte j = 4w + k is channel c of output pixel (x, y); one division for the first byte, then increments.
  const uint j0 = 4u * w;
  uint pixel = j0 / C;
  uint c = j0 - pixel * C;
  uint y = pixel / pc.out_width;
  uint x = pixel - y * pc.out_width;
  uint word = 0u;
  for (uint k = 0u; k < 4u; ++k) {
    if (j0 + k >= pc.out_bytes) break;
    uint sum = 0u;
    for (uint dy = 0u; dy < f; ++dy) {
      const uint first = ((y * f + dy) * pc.width + x * f) * C + c;
      for (uint dx = 0u; dx < f; ++dx) sum += in_byte(first + dx * C);
    }
    word |= ((sum + count / 2u) / count) << (8u * k);
    if (++c == C) {
      c = 0u;
      if (++x == pc.out_width) {
        x = 0u;
        ++y;
      }
    }
  }
  out_words[w] = word;
}
