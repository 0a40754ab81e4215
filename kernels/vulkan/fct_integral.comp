// FCT step 1: the 32-bit unsigned integral image of the frame, word for word reference::fct::
// integral_image: (w+1) x (h+1) uints, row y+1 / column x+1 holding the sum of the grey levels of the
// pixels above and to the left, first row and column 0; sums wrap modulo 2^32 (each rectangle's four-corner
// sum is exact either way). The grey level is the pixel (C = 1) or (29 B + 150 G + 77 R + 128) >> 8.
// Two dispatches (STEP):
//  0 rows:    one invocation per row r of the integral image, 0..h: row 0 is zeroed; row r = y+1 gets
//             column 0 = 0 and the running sums of frame row y (a row prefix sum only);
//  1 columns: one invocation per column x, 0..w: the prefix sum down the column turns the row sums into
//             the integral image (column 0 stays 0).
// Only integer additions: any order gives the reference's words.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "fct_abi.h"

layout(local_size_x_id = AQV_FCT_SPEC_LOCAL_SIZE) in;
layout(constant_id = AQV_FCT_SPEC_CHANNELS) const uint C = 1;  // frame channels, 1 or 3
layout(constant_id = AQV_FCT_SPEC_STEP) const uint STEP = AQV_FCT_INTEGRAL_ROWS;  // AQV_FCT_INTEGRAL_*

layout(push_constant) uniform Push { AQV_FCT_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

layout(std430, binding = AQV_FCT_BINDING_FRAME) readonly buffer Frame { uint frame_words[]; };  // u8, C channels, tight rows
layout(std430, binding = AQV_FCT_BINDING_INTEGRAL) buffer Integral { uint ii[]; };             // [(h+1)][(w+1)]

uint item_index() {
  return (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
}

uint frame_byte(uint b) { return (frame_words[b >> 2] >> ((b & 3u) * 8u)) & 0xffu; }

void main() {
  const uint i = item_index();
  if (i >= pc.items) return;
  const uint w = pc.width, h = pc.height, stride = w + 1u;
  if (STEP == uint(AQV_FCT_INTEGRAL_ROWS)) {
    const uint row = i * stride;
    ii[row] = 0u;
    if (i == 0u) {
      for (uint x = 1u; x <= w; ++x) ii[x] = 0u;
      return;
    }
    const uint first = (i - 1u) * w * C;  // frame row y = i - 1
    uint line = 0u;
    for (uint x = 0u; x < w; ++x) {
      const uint b = first + x * C;
      uint grey;
      if (C == 1u) {
        grey = frame_byte(b);
      } else {
        grey = (29u * frame_byte(b) + 150u * frame_byte(b + 1u) + 77u * frame_byte(b + 2u) + 128u) >> 8;
      }
      line += grey;
      ii[row + x + 1u] = line;
    }
  } else {
    uint sum = 0u;
    for (uint y = 1u; y <= h; ++y) {
      const uint at = y * stride + i;
      sum += ii[at];
      ii[at] = sum;
    }
  }
}
