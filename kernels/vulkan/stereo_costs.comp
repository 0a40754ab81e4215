// The matching cost volume, bit for bit reference::matching_costs: one invocation per left pixel, which
// writes its cost_words words, 4 u8 costs each (kernels/common/stereo_abi.h): the Hamming distance of
// the left census at x and the right census at x - (min_disparity + d), or outside_cost where that is
// left of the image; 0 in the bytes past num_disparities.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "stereo_abi.h"

layout(local_size_x_id = AQV_STEREO_SPEC_LOCAL_SIZE) in;
layout(constant_id = AQV_STEREO_SPEC_DISPARITIES) const uint D = 64;

layout(push_constant) uniform Push { AQV_STEREO_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

layout(std430, binding = AQV_STEREO_BINDING_CENSUS) readonly buffer Census { uint census[]; };
layout(std430, binding = AQV_STEREO_BINDING_COSTS) writeonly buffer Costs { uint costs[]; };

uint item_index() {
  return (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
}

void main() {
  const uint p = item_index();
  if (p >= pc.items) return;
  const uint y = p / pc.width, x = p - y * pc.width;
  const uint right = 2u * pc.width * pc.height;  // the right census's first word
  const uint l0 = census[2u * p], l1 = census[2u * p + 1u];
  for (uint k = 0u; k < pc.cost_words; ++k) {
    uint word = 0u;
    for (uint b = 0u; b < 4u; ++b) {
      const uint d = 4u * k + b;
      if (d >= D) break;
      const int xr = int(x) - int(pc.min_disparity + d);
      uint cost = pc.outside_cost;
      if (xr >= 0) {
        const uint r = right + 2u * (y * pc.width + uint(xr));
        cost = uint(bitCount(l0 ^ census[r]) + bitCount(l1 ^ census[r + 1u]));
      }
      word |= cost << (8u * b);
    }
    costs[p * pc.cost_words + k] = word;
  }
}
