// The costs along one path direction r = (dx, dy), added into the sums, bit for bit reference::path_costs
// summed as reference::aggregated_costs: one invocation per path line (a row for horizontal r, a column
// for vertical r, and for a diagonal each of the width + height - 1 lines that start on the image's entry
// row or column), walking its line and keeping the previous pixel's path costs L in a private vector,
// two 16-bit values per word. Every pixel lies on exactly one line of a direction, so each dispatch
// writes (accumulate 0) or adds to (accumulate 1) every sum once: no atomics, no barriers between steps.
// The sums never exceed 8 (AQV_CENSUS_BITS + AQV_STEREO_MAX_P2) < 2^16, so adding two packed halves in
// one 32-bit add never carries from the low half into the high one.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "stereo_abi.h"

layout(local_size_x_id = AQV_STEREO_SPEC_LOCAL_SIZE) in;
layout(constant_id = AQV_STEREO_SPEC_DISPARITIES) const uint D = 64;
const uint LW = (D + 1u) / 2u;  // words of a path-cost vector

layout(push_constant) uniform Push { AQV_STEREO_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

layout(std430, binding = AQV_STEREO_BINDING_LEFT) readonly buffer Left { uint left_words[]; };
layout(std430, binding = AQV_STEREO_BINDING_COSTS) readonly buffer Costs { uint costs[]; };
layout(std430, binding = AQV_STEREO_BINDING_SUMS) buffer Sums { uint sums[]; };

// A neighbour past either end of the disparity axis: never wins the d -+ 1 term (PAD + P1 < 2^16).
const uint PAD = 0x7fffu;
const bool ODD = (D & 1u) == 1u;

uint item_index() {
  return (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
}

uint grey(uint i) { return (left_words[i >> 2] >> ((i & 3u) * 8u)) & 0xffu; }

// Costs 2k and 2k + 1 of pixel p (low and high half).
uvec2 cost_pair(uint p, uint k) {
  const uint word = costs[p * pc.cost_words + (k >> 1)] >> ((k & 1u) * 16u);
  return uvec2(word & 0xffu, (word >> 8) & 0xffu);
}

void add_sums(uint i, uint packed) {
  if (pc.accumulate != 0u) sums[i] += packed;
  else sums[i] = packed;
}

uint L[LW];

void main() {
  const uint line = item_index();
  if (line >= pc.items) return;
  const int w = int(pc.width), h = int(pc.height), dx = pc.dx, dy = pc.dy;
  // The line's first pixel: the one whose p - r is outside the image.
  int x, y;
  if (dy == 0) {
    x = dx > 0 ? 0 : w - 1;
    y = int(line);
  } else if (dx == 0) {
    x = int(line);
    y = dy > 0 ? 0 : h - 1;
  } else if (line < pc.width) {
    x = int(line);
    y = dy > 0 ? 0 : h - 1;
  } else {
    const int j = int(line - pc.width) + 1;  // 1 .. h - 1 down (or up) the entry column
    x = dx > 0 ? 0 : w - 1;
    y = dy > 0 ? j : h - 1 - j;
  }
  uint p = uint(y) * pc.width + uint(x);
  // At the first pixel L = C.
  uint m = 0xffffu;
  for (uint k = 0u; k < LW; ++k) {
    const uvec2 c = cost_pair(p, k);
    const bool phantom = ODD && k == LW - 1u;  // the half past the last disparity
    L[k] = c.x | ((phantom ? PAD : c.y) << 16);
    m = min(m, phantom ? c.x : min(c.x, c.y));
    add_sums(p * pc.sum_words + k, c.x | ((phantom ? 0u : c.y) << 16));
  }
  const uint p1 = pc.p1;
  for (;;) {
    const uint q = p;
    x += dx;
    y += dy;
    if (x < 0 || x >= w || y < 0 || y >= h) break;
    p = uint(y) * pc.width + uint(x);
    uint p2 = pc.p2;
    if (pc.p2_gradient > 0u) {
      const uint a = grey(p), b = grey(q);
      const uint step = a > b ? a - b : b - a;
      p2 = max(p1, pc.p2 * pc.p2_gradient / (pc.p2_gradient + step));
    }
    const uint jump = m + p2;
    uint below = PAD;  // L(d - 1) of the low half: the previous word's old high half
    uint word = L[0];
    uint least = 0xffffu;
    for (uint k = 0u; k < LW; ++k) {
      const uint next = k + 1u < LW ? L[k + 1u] : PAD;
      const uint lo = word & 0xffffu, hi = word >> 16, above = next & 0xffffu;
      const uint best_lo = min(min(lo, min(below, hi) + p1), jump);
      const uint best_hi = min(min(hi, min(lo, above) + p1), jump);
      const uvec2 c = cost_pair(p, k);
      const uint v_lo = c.x + best_lo - m;
      const bool phantom = ODD && k == LW - 1u;
      const uint v_hi = phantom ? PAD : c.y + best_hi - m;
      L[k] = v_lo | (v_hi << 16);
      least = min(least, min(v_lo, v_hi));  // PAD is above every path cost
      add_sums(p * pc.sum_words + k, v_lo | ((phantom ? 0u : v_hi) << 16));
      below = hi;
      word = next;
    }
    m = least;
  }
}
