// MSRCR step 3: per pixel and channel, the retinex value of reference::msrcr (same operations, same
// order, every float `precise` so nothing is fused or reassociated):
//   msr = 0; for s: msr = msr + (ln_pixel[l] - msrcr_log(max(blurred, 1))); msr = msr * inv_scales;
//   v = colour ? (ln_alpha_pixel[l] - ln_sum[sum of levels]) * msr : msr.
// The blurred planes (planes B) and the retinex planes are [x][y] (transposed, padded) arrays; one
// invocation per column x and 4 adjacent rows (vec4 loads and stores). In balance mode each real pixel's
// histogram bin is counted (the histogram is cleared before this dispatch).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "msrcr_abi.h"

layout(local_size_x_id = AQV_MSRCR_SPEC_LOCAL_SIZE) in;
layout(constant_id = AQV_MSRCR_SPEC_CHANNELS) const uint C = 3;  // output channels
layout(constant_id = AQV_MSRCR_SPEC_SCALES) const uint S = 3;  // scales
layout(constant_id = AQV_MSRCR_SPEC_MODE) const uint MODE = AQV_MSRCR_OUTPUT_BALANCE;
// 1: read the tables through the uniform buffer (cheaper gathers on CPU devices), 0: the storage buffer
// (divergent indices; preferred on GPUs whose constant caches serialise them).
layout(constant_id = AQV_MSRCR_SPEC_TABLES_UBO) const uint TABLES_UBO = 0;
// 1: read the blurred planes and intensities through uniform texel buffers (views of the same buffers).
layout(constant_id = AQV_MSRCR_SPEC_TEXEL_READS) const uint TEXEL_READS = 0;

layout(push_constant) uniform Push { AQV_MSRCR_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

struct BoxPass {
  int radius;
  float end_weight;
  float inv_weight;
  int reserved;
};

// The same buffer, bound twice: the layouts coincide (16-byte structs and vec4 arrays).
layout(std430, binding = AQV_MSRCR_BINDING_TABLES) readonly buffer TablesS {
  BoxPass box[AQV_MSRCR_TABLE_BOX_PASSES];
  vec4 values[AQV_MSRCR_TABLE_VEC4S];
} tables_s;
layout(std140, binding = AQV_MSRCR_BINDING_TABLES_UNIFORM) uniform TablesU {
  BoxPass box[AQV_MSRCR_TABLE_BOX_PASSES];
  vec4 values[AQV_MSRCR_TABLE_VEC4S];
} tables_u;

layout(std430, binding = AQV_MSRCR_BINDING_INTENSITY) readonly buffer Intensity { vec4 intensity4[]; };  // [c][y][x]
layout(std430, binding = AQV_MSRCR_BINDING_PLANES_B) readonly buffer Blurred { vec4 blurred4[]; };      // [c][s][x][y] (planes B)
layout(std430, binding = AQV_MSRCR_BINDING_RETINEX) writeonly buffer Retinex { vec4 retinex4[]; };     // [c][x][y]
layout(std430, binding = AQV_MSRCR_BINDING_HISTOGRAM) buffer Histogram { uint histogram[]; };
layout(binding = AQV_MSRCR_BINDING_B_TEXELS) uniform samplerBuffer blurred_texels;    // RGBA32F view of planes B
layout(binding = AQV_MSRCR_BINDING_INTENSITY_SCALARS) uniform samplerBuffer intensity_scalars;  // R32F view of the intensity planes

vec4 blurred_at(uint i) {
  if (TEXEL_READS != 0u) return texelFetch(blurred_texels, int(i));
  return blurred4[i];
}

float intensity_at(uint i) {
  if (TEXEL_READS != 0u) return texelFetch(intensity_scalars, int(i)).x;
  return intensity4[i >> 2][i & 3u];
}

uint item_index() {
  return (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
}

float table(uint i) {
  if (TABLES_UBO != 0u) return tables_u.values[i >> 2][i & 3u];
  return tables_s.values[i >> 2][i & 3u];
}

// reference::msrcr_log, per component: exponent, table cell of the top mantissa bits, degree-4 log1p
// around the cell centre.
vec4 msrcr_log(vec4 x) {
  const uvec4 bits = floatBitsToUint(x);
  const ivec4 exponent = ivec4((bits >> 23) & 0xffu) - 127;
  const uvec4 cell = (bits >> (23 - AQV_LOG_TABLE_BITS)) & uint(AQV_LOG_TABLE_SIZE - 1);
  precise vec4 m = uintBitsToFloat((bits & 0x007fffffu) | 0x3f800000u);
  precise vec4 centre = uintBitsToFloat(0x3f800000u | (cell << (23 - AQV_LOG_TABLE_BITS)) | (1u << (22 - AQV_LOG_TABLE_BITS)));
  const vec4 inv_cell = vec4(table(AQV_MSRCR_TABLE_INV_CELL + cell.x), table(AQV_MSRCR_TABLE_INV_CELL + cell.y),
                             table(AQV_MSRCR_TABLE_INV_CELL + cell.z), table(AQV_MSRCR_TABLE_INV_CELL + cell.w));
  const vec4 ln_cell = vec4(table(AQV_MSRCR_TABLE_LN_CELL + cell.x), table(AQV_MSRCR_TABLE_LN_CELL + cell.y),
                            table(AQV_MSRCR_TABLE_LN_CELL + cell.z), table(AQV_MSRCR_TABLE_LN_CELL + cell.w));
  precise vec4 t = (m - centre) * inv_cell;
  precise vec4 p = vec4(-0.25);
  p = p * t + 0.333333343;  // float(1/3) = 0x3eaaaaab, as in the reference
  p = p * t - 0.5;
  p = p * t + 1.0;
  p = p * t;
  precise vec4 result = vec4(exponent) * AQV_LN2 + (ln_cell + p);
  return result;
}

// reference::balance_bin: floor(v * 1024 + 32768) clamped to [0, bins - 1]; NaN gives 0.
uint balance_bin(float v) {
  precise float scaled = floor(v * AQV_MSRCR_HIST_SCALE + AQV_MSRCR_HIST_OFFSET);
  if (!(scaled >= 0.0)) return 0u;
  if (scaled >= float(AQV_MSRCR_HIST_BINS - 1)) return uint(AQV_MSRCR_HIST_BINS - 1);
  return uint(scaled);
}

void main() {
  const uint t = item_index();
  if (t >= pc.items) return;
  const uint qh = pc.padded_height >> 2;
  const uint x = t / qh, g = t - x * qh;
  const uint y0 = 4u * g;
  const uint plane4 = pc.plane_size >> 2;
  const uint at = x * qh + g;  // this invocation's vec4 in an [x][y] plane

  // Levels l = I of the 4 pixels (x, y0..y0+3) per channel, from the [y][x] intensity planes (the
  // padding rows hold 1.0 and are never counted).
  uvec4 level[3];
  uvec4 sum_levels = uvec4(0u);
  for (uint c = 0u; c < C; ++c) {
    for (uint k = 0u; k < 4u; ++k) {
      const uint i = c * pc.plane_size + (y0 + k) * pc.padded_width + x;
      level[c][k] = uint(intensity_at(i));
    }
    sum_levels += level[c];
  }
  vec4 ln_sum = vec4(0.0);
  if (C == 3u)
    ln_sum = vec4(table(AQV_MSRCR_TABLE_LN_SUM + sum_levels.x), table(AQV_MSRCR_TABLE_LN_SUM + sum_levels.y),
                  table(AQV_MSRCR_TABLE_LN_SUM + sum_levels.z), table(AQV_MSRCR_TABLE_LN_SUM + sum_levels.w));
  for (uint c = 0u; c < C; ++c) {
    const uvec4 l = level[c];
    const vec4 ln_pixel = vec4(table(AQV_MSRCR_TABLE_LN_PIXEL + l.x), table(AQV_MSRCR_TABLE_LN_PIXEL + l.y), table(AQV_MSRCR_TABLE_LN_PIXEL + l.z),
                               table(AQV_MSRCR_TABLE_LN_PIXEL + l.w));
    precise vec4 msr = vec4(0.0);
    for (uint s = 0u; s < S; ++s) {
      precise vec4 b = max(blurred_at((c * S + s) * plane4 + at), vec4(1.0));
      precise vec4 term = ln_pixel - msrcr_log(b);
      msr = msr + term;
    }
    msr = msr * pc.inv_scales;
    precise vec4 v = msr;
    if (C == 3u) {
      const vec4 ln_alpha = vec4(table(AQV_MSRCR_TABLE_LN_ALPHA_PIXEL + l.x), table(AQV_MSRCR_TABLE_LN_ALPHA_PIXEL + l.y),
                                 table(AQV_MSRCR_TABLE_LN_ALPHA_PIXEL + l.z), table(AQV_MSRCR_TABLE_LN_ALPHA_PIXEL + l.w));
      precise vec4 crf = ln_alpha - ln_sum;
      v = crf * msr;
    }
    retinex4[c * plane4 + at] = v;
    if (MODE == uint(AQV_MSRCR_OUTPUT_BALANCE)) {
      for (uint k = 0u; k < 4u; ++k)
        if (y0 + k < pc.height) atomicAdd(histogram[c * uint(AQV_MSRCR_HIST_BINS) + balance_bin(v[k])], 1u);
    }
  }
}
