// The 9x7 census of both grey images, bit for bit reference::census_transform: one invocation per pixel
// of either image (items = 2 * width * height, the left image's pixels first), two words each, into the
// census buffer (left then right, kernels/common/stereo_abi.h). Coordinates outside are clamped.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "stereo_abi.h"
#include "stereo_constants.h"

layout(local_size_x_id = AQV_STEREO_SPEC_LOCAL_SIZE) in;

layout(push_constant) uniform Push { AQV_STEREO_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

layout(std430, binding = AQV_STEREO_BINDING_LEFT) readonly buffer Left { uint left_words[]; };
layout(std430, binding = AQV_STEREO_BINDING_RIGHT) readonly buffer Right { uint right_words[]; };
layout(std430, binding = AQV_STEREO_BINDING_CENSUS) writeonly buffer Census { uint census[]; };

uint item_index() {
  return (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
}

uint grey(bool right, uint i) {
  const uint word = right ? right_words[i >> 2] : left_words[i >> 2];
  return (word >> ((i & 3u) * 8u)) & 0xffu;
}

void main() {
  const uint i = item_index();
  if (i >= pc.items) return;
  const uint pixels = pc.width * pc.height;
  const bool right = i >= pixels;
  const uint p = right ? i - pixels : i;
  const int w = int(pc.width), h = int(pc.height);
  const int y = int(p / pc.width), x = int(p - uint(y) * pc.width);
  const uint centre = grey(right, p);
  uint words[2] = uint[2](0u, 0u);
  uint bit = 0u;
  for (int dy = -AQV_CENSUS_HALF_HEIGHT; dy <= AQV_CENSUS_HALF_HEIGHT; ++dy) {
    const uint row = uint(clamp(y + dy, 0, h - 1)) * pc.width;
    for (int dx = -AQV_CENSUS_HALF_WIDTH; dx <= AQV_CENSUS_HALF_WIDTH; ++dx) {
      if (dx == 0 && dy == 0) continue;
      if (grey(right, row + uint(clamp(x + dx, 0, w - 1))) < centre) words[bit >> 5] |= 1u << (bit & 31u);
      ++bit;
    }
  }
  census[2u * i] = words[0];
  census[2u * i + 1u] = words[1];
}
