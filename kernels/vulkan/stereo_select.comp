// Disparity x 16 from the aggregated costs, bit for bit reference::select_disparities: one invocation
// per output word (two s16 pixels in raster order, so that every word has one writer). Per pixel: the
// winner d* (smallest d on ties), uniqueness, the right pixel's own winner found on the fly from the
// same sums (S((xr + min + d), d) over the d whose left pixel is inside), the left-right check and the
// sub-pixel offset with the reference's unsigned division.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "stereo_abi.h"
#include "stereo_constants.h"

layout(local_size_x_id = AQV_STEREO_SPEC_LOCAL_SIZE) in;
layout(constant_id = AQV_STEREO_SPEC_DISPARITIES) const uint D = 64;

layout(push_constant) uniform Push { AQV_STEREO_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

layout(std430, binding = AQV_STEREO_BINDING_SUMS) readonly buffer Sums { uint sums[]; };
layout(std430, binding = AQV_STEREO_BINDING_OUTPUT) writeonly buffer Output { uint out_words[]; };

uint item_index() {
  return (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
}

uint sum_at(uint p, uint d) { return (sums[p * pc.sum_words + (d >> 1)] >> ((d & 1u) * 16u)) & 0xffffu; }

int disparity(uint p) {
  const uint y = p / pc.width, x = p - y * pc.width;
  // The smallest cost, the smallest d on ties: one min over (cost << 8 | d), d < 256.
  uint packed = 0xffffffffu;
  for (uint d = 0u; d < D; ++d) packed = min(packed, (sum_at(p, d) << 8) | d);
  const uint best = packed & 0xffu, smin = packed >> 8;
  if (pc.uniqueness > 0u) {
    const uint bound = smin * 100u, scale = 100u - pc.uniqueness;
    for (uint d = 0u; d < D; ++d)
      if ((d + 1u < best || d > best + 1u) && sum_at(p, d) * scale < bound) return AQV_STEREO_INVALID;
  }
  if (pc.lr_max_diff >= 0) {
    const int xr = int(x) - int(pc.min_disparity + best);
    if (xr >= 0) {
      const uint row = y * pc.width;
      uint right = 0xffffffffu;
      for (uint d = 0u; d < D; ++d) {
        const uint xl = uint(xr) + pc.min_disparity + d;
        if (xl >= pc.width) break;
        right = min(right, (sum_at(row + xl, d) << 8) | d);
      }
      if (abs(int(best) - int(right & 0xffu)) > pc.lr_max_diff) return AQV_STEREO_INVALID;
    }
  }
  int offset = 0;
  if (pc.subpixel != 0u && best > 0u && best + 1u < D) {
    const int a = int(sum_at(p, best - 1u)), b = int(sum_at(p, best + 1u));
    const int e = max(a + b - 2 * int(smin), 1);
    // floor((16 (a - b) + e) / (2 e)) as the reference computes it: a non-negative dividend 32 e larger.
    offset = int(uint(16 * (a - b) + e + 32 * e) / uint(2 * e)) - 16;
  }
  return AQV_STEREO_SUBPIXEL_SCALE * int(pc.min_disparity + best) + offset;
}

void main() {
  const uint i = item_index();
  if (i >= pc.items) return;
  const uint pixels = pc.width * pc.height, p = 2u * i;
  uint word = uint(disparity(p)) & 0xffffu;
  if (p + 1u < pixels) word |= (uint(disparity(p + 1u)) & 0xffffu) << 16;
  out_words[i] = word;
}
