// Bilinear demosaicing to BGR, byte for byte reference::debayer_bilinear: every output pixel is the
// interior formula at (clamp(x, 1, w-2), clamp(y, 1, h-2)) (the border copies its nearest interior pixel),
// integer averages rounded half up. One invocation per uint32 word (4 bytes) of the tightly packed BGR
// output, so that every word has one writer; the mosaic is read as uint words.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "debayer_abi.h"

layout(local_size_x_id = AQV_DEBAYER_SPEC_LOCAL_SIZE) in;

layout(push_constant) uniform Push { AQV_DEBAYER_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

layout(std430, binding = AQV_DEBAYER_BINDING_INPUT) readonly buffer Input { uint in_words[]; };
layout(std430, binding = AQV_DEBAYER_BINDING_OUTPUT) writeonly buffer Output { uint out_words[]; };

uint item_index() {
  return (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
}

uint px(uint x, uint y) {
  const uint i = y * pc.width + x;
  return (in_words[i >> 2] >> ((i & 3u) * 8u)) & 0xffu;
}

// 0 = B, 1 = G, 2 = R at (x, y), from the layout's table (rectify_constants.h).
uint colour_at(uint x, uint y) { return (pc.table >> (2u * (((y & 1u) << 1) | (x & 1u)))) & 3u; }

// Channel c at interior pixel (x, y).
uint debayer(uint x, uint y, uint c) {
  const uint own = colour_at(x, y);
  if (c == own) return px(x, y);
  if (own != 1u) {
    if (c == 1u) return (px(x, y - 1u) + px(x, y + 1u) + px(x - 1u, y) + px(x + 1u, y) + 2u) >> 2;
    return (px(x - 1u, y - 1u) + px(x + 1u, y - 1u) + px(x - 1u, y + 1u) + px(x + 1u, y + 1u) + 2u) >> 2;
  }
  if (c == colour_at(x + 1u, y)) return (px(x - 1u, y) + px(x + 1u, y) + 1u) >> 1;
  return (px(x, y - 1u) + px(x, y + 1u) + 1u) >> 1;
}

void main() {
  const uint w = item_index();
  if (w >= pc.items) return;
  const uint j0 = 4u * w;
  uint pixel = j0 / 3u;
  uint c = j0 - pixel * 3u;
  uint y = pixel / pc.width;
  uint x = pixel - y * pc.width;
  uint word = 0u;
  for (uint k = 0u; k < 4u; ++k) {
    if (j0 + k >= pc.out_bytes) break;
    word |= debayer(clamp(x, 1u, pc.width - 2u), clamp(y, 1u, pc.height - 2u), c) << (8u * k);
    if (++c == 3u) {
      c = 0u;
      if (++x == pc.width) {
        x = 0u;
        ++y;
      }
    }
  }
  out_words[w] = word;
}
