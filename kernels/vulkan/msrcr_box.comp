// MSRCR step 2: one extended-box pass of reference::box_blur, for all C*S planes in one dispatch (the
// plane is gl_WorkGroupID.z = c*S + s). A plane is a padded_height x padded_width array ([y][x], the
// column passes) or its transpose ([x][y], the row passes; the last column pass stores transposed);
// either way this kernel runs along the first index: one invocation per 4 adjacent lines (vec4 loads
// and stores), each walking its lines sequentially. SRC (0 intensity of channel c, 1 planes A, 2 planes B) and DST (1 A,
// 2 B) are specialisation constants, so each ping-pong direction is its own pipeline.
// The arithmetic is reference::box_pass_line's, operation for operation (all float values `precise`):
//   sum = sum_{j=-r..r} x[m(j)] in increasing j; for i > 0: sum = sum + x[m(i+r)]; sum = sum - x[m(i-r-1)];
//   out = (sum + a * (x[m(i-r-1)] + x[m(i+r+1)])) * inv,  m = reflect-101;
// x[m(i+r)] is the previous step's x[m(i-1+r+1)], kept in a register.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "msrcr_abi.h"

layout(local_size_x_id = AQV_MSRCR_SPEC_LOCAL_SIZE) in;
layout(constant_id = AQV_MSRCR_SPEC_SCALES) const uint S = 3;     // scales
layout(constant_id = AQV_MSRCR_SPEC_SOURCE) const uint SRC = 0;   // 0 intensity, 1 A, 2 B
layout(constant_id = AQV_MSRCR_SPEC_TARGET) const uint DST = 1;   // 1 A, 2 B
layout(constant_id = AQV_MSRCR_SPEC_LONG) const uint LONG = 0;  // 1: some radius of this pass exceeds line length - 2
// 1 (the last column pass): store transposed, into [x][y] planes of padded_height samples per x, so that
// the row passes run along the first index too. Rows past the image height are never written there.
layout(constant_id = AQV_MSRCR_SPEC_TRANSPOSE) const uint TRANSPOSE = 0;
// 1: read the source planes through uniform texel buffers (RGBA32F views of the same buffers): lavapipe
// gathers those without per-lane branches, GPUs read them through the texture cache. 0: storage buffers.
layout(constant_id = AQV_MSRCR_SPEC_TEXEL_READS) const uint TEXEL_READS = 0;

layout(push_constant) uniform Push { AQV_MSRCR_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

struct BoxPass {
  int radius;
  float end_weight;
  float inv_weight;
  int reserved;
};

// The plan's tables (the same buffer is also bound as a storage buffer at binding 2).
layout(std140, binding = AQV_MSRCR_BINDING_TABLES_UNIFORM) uniform Tables {
  BoxPass box[AQV_MSRCR_TABLE_BOX_PASSES];  // [axis][s][pass]
  vec4 values[AQV_MSRCR_TABLE_VEC4S];
} tables;

layout(std430, binding = AQV_MSRCR_BINDING_INTENSITY) readonly buffer Intensity { vec4 intensity4[]; };
layout(std430, binding = AQV_MSRCR_BINDING_PLANES_A) buffer PlanesA { vec4 a4[]; };
layout(std430, binding = AQV_MSRCR_BINDING_PLANES_B) buffer PlanesB { vec4 b4[]; };
layout(std430, binding = AQV_MSRCR_BINDING_PLANES_A) buffer PlanesA1 { float a1[]; };  // the same buffers, for transposed stores
layout(std430, binding = AQV_MSRCR_BINDING_PLANES_B) buffer PlanesB1 { float b1[]; };
layout(binding = AQV_MSRCR_BINDING_INTENSITY_TEXELS) uniform samplerBuffer intensity_texels;  // the same buffers again, for reads
layout(binding = AQV_MSRCR_BINDING_A_TEXELS) uniform samplerBuffer a_texels;
layout(binding = AQV_MSRCR_BINDING_B_TEXELS) uniform samplerBuffer b_texels;

uint item_index() {
  return (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
}

vec4 load_src(uint i) {
  if (TEXEL_READS != 0u) {
    if (SRC == uint(AQV_MSRCR_PLANES_INTENSITY)) return texelFetch(intensity_texels, int(i));
    if (SRC == uint(AQV_MSRCR_PLANES_A)) return texelFetch(a_texels, int(i));
    return texelFetch(b_texels, int(i));
  }
  if (SRC == uint(AQV_MSRCR_PLANES_INTENSITY)) return intensity4[i];
  if (SRC == uint(AQV_MSRCR_PLANES_A)) return a4[i];
  return b4[i];
}

void store_dst1(uint i, float v) {
  if (DST == uint(AQV_MSRCR_PLANES_A)) a1[i] = v;
  else b1[i] = v;
}

// Stores the 4 samples of step `i` of the lines at vec4 `q` of a plane starting at vec4 `plane4_base`.
void store_step(uint plane4_base, uint q, uint i, uint st, vec4 v) {
  if (TRANSPOSE == 0u) {
    if (DST == uint(AQV_MSRCR_PLANES_A)) a4[plane4_base + q + i * st] = v;
    else b4[plane4_base + q + i * st] = v;
  } else {
    const uint base = 4u * plane4_base + 4u * q * pc.padded_height + i;
    store_dst1(base, v.x);
    store_dst1(base + pc.padded_height, v.y);
    store_dst1(base + 2u * pc.padded_height, v.z);
    store_dst1(base + 3u * pc.padded_height, v.w);
  }
}

// reference::reflect101 for i in [-r-1, n+r]. When r <= n-2 one mirror is enough (no division);
// otherwise the support wraps again and again (reflect101(-i) == reflect101(i), so the remainder is
// taken of |i|: GLSL's % needs non-negative operands).
int reflect101(int i, int n) {
  if (LONG == 0u) return i < 0 ? -i : (i >= n ? 2 * n - 2 - i : i);
  if (i >= 0 && i < n) return i;
  if (n == 1) return 0;
  const uint period = uint(2 * (n - 1));
  const uint j = uint(abs(i)) % period;
  return int(j < uint(n) ? j : period - j);
}

void main() {
  const uint q = item_index();
  if (q >= pc.items) return;
  const uint plane = gl_WorkGroupID.z;
  const uint c = plane / S, s = plane - c * S;
  const BoxPass bp = tables.box[(pc.axis * AQV_MSRCR_MAX_SCALES + s) * AQV_MSRCR_MAX_BOX_PASSES + pc.pass_index];
  const int r = bp.radius;
  const uint plane4 = pc.plane_size >> 2;
  const uint src = (SRC == uint(AQV_MSRCR_PLANES_INTENSITY) ? c : plane) * plane4 + q;
  const uint dst_plane = plane * plane4;
  const uint st = pc.line_stride4;
  const int n = int(pc.line_length);
  const float a = bp.end_weight, inv = bp.inv_weight;

  // Indices inside [0, n) are used as they are; only the border steps reflect.
  precise vec4 sum = vec4(0.0);
  const int j_direct_end = min(r, n - 1);  // j in [0, j_direct_end] needs no reflection
  for (int j = -r; j < 0; ++j) sum = sum + load_src(src + uint(reflect101(j, n)) * st);
  for (int j = 0; j <= j_direct_end; ++j) sum = sum + load_src(src + uint(j) * st);
  for (int j = j_direct_end + 1; j <= r; ++j) sum = sum + load_src(src + uint(reflect101(j, n)) * st);
  precise vec4 leaving = load_src(src + uint(reflect101(-r - 1, n)) * st);
  precise vec4 beyond = load_src(src + uint(reflect101(r + 1, n)) * st);
  precise vec4 ends = leaving + beyond;
  precise vec4 y = (sum + a * ends) * inv;
  store_step(dst_plane, q, 0u, st, y);
  precise vec4 entering = beyond;
#define AQV_BOX_STEP(LEAVING_INDEX, BEYOND_INDEX)            \
  leaving = load_src(src + uint(LEAVING_INDEX) * st);        \
  beyond = load_src(src + uint(BEYOND_INDEX) * st);          \
  sum = sum + entering;                                      \
  sum = sum - leaving;                                       \
  ends = leaving + beyond;                                   \
  y = (sum + a * ends) * inv;                                \
  store_step(dst_plane, q, uint(i), st, y);                  \
  entering = beyond;
  // Steps i in [1, i0): i - r - 1 < 0; [i0, i1): both ends inside; [i1, n): i + r + 1 >= n (or i < i0).
  const int i0 = clamp(r + 1, 1, n);
  const int i1 = max(i0, n - r - 1);
  for (int i = 1; i < i0; ++i) {
    AQV_BOX_STEP(reflect101(i - r - 1, n), reflect101(i + r + 1, n))
  }
  for (int i = i0; i < i1; ++i) {
    AQV_BOX_STEP(i - r - 1, i + r + 1)
  }
  for (int i = i1; i < n; ++i) {
    AQV_BOX_STEP(reflect101(i - r - 1, n), reflect101(i + r + 1, n))
  }
}
