// Bilinear remapping in fixed point, byte for byte reference::remap_bilinear: each output sample is
// (sum of the 2 x 2 neighbours' samples times their 15-bit weights + (1 << 14)) >> 15, a neighbour outside
// the input counting 0. One invocation per uint32 word (4 bytes) of the tightly packed u8 output (C
// channels interleaved), so that every word has one writer; the input is read as uint words.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "remap_abi.h"
#include "rectify_constants.h"

layout(local_size_x_id = AQV_REMAP_SPEC_LOCAL_SIZE) in;
layout(constant_id = AQV_REMAP_SPEC_CHANNELS) const uint C = 1;  // channels

layout(push_constant) uniform Push { AQV_REMAP_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

layout(std430, binding = AQV_REMAP_BINDING_INPUT) readonly buffer Input { uint in_words[]; };
layout(std430, binding = AQV_REMAP_BINDING_XY) readonly buffer Xy { uint xy_words[]; };
layout(std430, binding = AQV_REMAP_BINDING_FRAC) readonly buffer Frac { uint frac_words[]; };
layout(std430, binding = AQV_REMAP_BINDING_OUTPUT) writeonly buffer Output { uint out_words[]; };

uint item_index() {
  return (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
}

uint in_byte(uint i) { return (in_words[i >> 2] >> ((i & 3u) * 8u)) & 0xffu; }

// Channel c of input pixel (x, y), 0 outside (a negative coordinate is a huge uint).
uint sample_at(int x, int y, uint c) {
  if (uint(x) >= pc.in_width || uint(y) >= pc.in_height) return 0u;
  return in_byte((uint(y) * pc.in_width + uint(x)) * C + c);
}

void main() {
  const uint w = item_index();
  if (w >= pc.items) return;
  const uint t = AQV_REMAP_TAB_SIZE;
  // Byte j = 4w + k is channel c of output pixel `pixel`; one division for the first byte, then increments.
  const uint j0 = 4u * w;
  uint pixel = j0 / C;
  uint c = j0 - pixel * C;
  uint word = 0u;
  for (uint k = 0u; k < 4u; ++k) {
    if (j0 + k >= pc.out_bytes) break;
    const uint xy = xy_words[pixel];
    const int sx = int(xy << 16) >> 16;  // the low int16, sign-extended
    const int sy = int(xy) >> 16;        // the high int16
    const uint f = (frac_words[pixel >> 1] >> ((pixel & 1u) * 16u)) & 0xffffu;
    const uint fx = f & (t - 1u), fy = f >> AQV_REMAP_INTER_BITS;
    const uint sum = (t - fx) * (t - fy) * AQV_REMAP_WEIGHT_SCALE * sample_at(sx, sy, c) +
                     fx * (t - fy) * AQV_REMAP_WEIGHT_SCALE * sample_at(sx + 1, sy, c) +
                     (t - fx) * fy * AQV_REMAP_WEIGHT_SCALE * sample_at(sx, sy + 1, c) +
                     fx * fy * AQV_REMAP_WEIGHT_SCALE * sample_at(sx + 1, sy + 1, c);
    word |= ((sum + (1u << (AQV_REMAP_COEF_BITS - 1))) >> AQV_REMAP_COEF_BITS) << (8u * k);
    if (++c == C) {
      c = 0u;
      ++pixel;
    }
  }
  out_words[w] = word;
}
