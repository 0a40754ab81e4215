// Mask post-processing step 1: one 3x3 binary morphology pass (reference::erode3x3 / dilate3x3: the
// minimum / maximum of the in-image neighbours; neighbours outside the image are ignored), or the
// region-of-interest AND alone. One invocation per uint32 word (4 pixels) of the tightly packed u8
// target, so that every word has one writer; bytes past the last pixel are written as 0. With ROI = 1
// the pass reads mask & roi instead of the mask (the AND of the first pass, fused into it).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "regions_abi.h"

layout(local_size_x_id = AQV_REGIONS_SPEC_LOCAL_SIZE) in;
// AQV_REGIONS_PASS_*: target &= roi, in place (no morphology pass); erode; dilate.
layout(constant_id = AQV_REGIONS_SPEC_PASS) const uint PASS = AQV_REGIONS_PASS_ERODE;
layout(constant_id = AQV_REGIONS_SPEC_ROI) const uint ROI = 0;  // 1: the source is mask & roi

layout(push_constant) uniform Push { AQV_REGIONS_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

layout(std430, binding = AQV_REGIONS_BINDING_SOURCE) readonly buffer Source { uint source_words[]; };  // u8, tight rows
layout(std430, binding = AQV_REGIONS_BINDING_TARGET) buffer Target { uint target_words[]; };           // u8, tight rows
layout(std430, binding = AQV_REGIONS_BINDING_ROI) readonly buffer Roi { uint roi_words[]; };        // u8, 255 inside

uint item_index() {
  return (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
}

uint byte_of(uint word, uint b) { return (word >> ((b & 3u) * 8u)) & 0xffu; }

uint source_byte(uint b) {
  uint v = byte_of(source_words[b >> 2], b);
  if (ROI != 0u) v &= byte_of(roi_words[b >> 2], b);
  return v;
}

void main() {
  const uint w = item_index();
  if (w >= pc.items) return;
  if (PASS == uint(AQV_REGIONS_PASS_ROI_ONLY)) {
    // Bitwise, like the reference's byte AND; the zero padding of the last word stays zero.
    target_words[w] &= roi_words[w];
    return;
  }
  const bool erode = PASS == uint(AQV_REGIONS_PASS_ERODE);
  // Byte j = 4w + k is pixel (x, y); one division for the first byte, then increments.
  const uint j0 = 4u * w;
  uint y = j0 / pc.width;
  uint x = j0 - y * pc.width;
  uint word = 0u;
  for (uint k = 0u; k < 4u; ++k) {
    if (j0 + k >= pc.pixels) break;
    const uint y_first = y > 0u ? y - 1u : 0u, y_last = min(y + 1u, pc.height - 1u);
    const uint x_first = x > 0u ? x - 1u : 0u, x_last = min(x + 1u, pc.width - 1u);
    uint v = erode ? 255u : 0u;
    for (uint yy = y_first; yy <= y_last; ++yy)
      for (uint xx = x_first; xx <= x_last; ++xx) {
        const uint s = source_byte(yy * pc.width + xx);
        v = erode ? min(v, s) : max(v, s);
      }
    word |= v << (8u * k);
    if (++x == pc.width) {
      x = 0u;
      ++y;
    }
  }
  target_words[w] = word;
}
