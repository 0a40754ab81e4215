// MSRCR step 5: the output image, one invocation per uint32 word (4 bytes) of the tightly packed u8
// output (C channels interleaved), from the retinex planes ([c][x][y], transposed and padded).
// Balance mode: reference::balance_level of the value's bin and the
// channel's bounds, in uint math; gain/offset mode: clamp(roundEven(gain * v + offset), 0, 255).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "msrcr_abi.h"

layout(local_size_x_id = AQV_MSRCR_SPEC_LOCAL_SIZE) in;
layout(constant_id = AQV_MSRCR_SPEC_CHANNELS) const uint C = 3;  // output channels
layout(constant_id = AQV_MSRCR_SPEC_MODE) const uint MODE = AQV_MSRCR_OUTPUT_BALANCE;
// 1: read retinex values and bounds through uniform texel buffers (views of the same buffers).
layout(constant_id = AQV_MSRCR_SPEC_TEXEL_READS) const uint TEXEL_READS = 0;

layout(push_constant) uniform Push { AQV_MSRCR_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

layout(std430, binding = AQV_MSRCR_BINDING_OUTPUT) writeonly buffer Output { uint out_words[]; };
layout(std430, binding = AQV_MSRCR_BINDING_RETINEX) readonly buffer Retinex { float retinex[]; };  // [c][x][y], padded
layout(std430, binding = AQV_MSRCR_BINDING_BOUNDS) readonly buffer Bounds { uint bounds[]; };
layout(binding = AQV_MSRCR_BINDING_RETINEX_SCALARS) uniform samplerBuffer retinex_scalars;  // R32F view of the retinex planes
layout(binding = AQV_MSRCR_BINDING_BOUNDS_SCALARS) uniform usamplerBuffer bounds_scalars;  // R32UI view of the bounds

float retinex_at(uint i) {
  if (TEXEL_READS != 0u) return texelFetch(retinex_scalars, int(i)).x;
  return retinex[i];
}

uint bound_at(uint i) {
  if (TEXEL_READS != 0u) return texelFetch(bounds_scalars, int(i)).x;
  return bounds[i];
}

uint item_index() {
  return (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
}

uint balance_bin(float v) {
  precise float scaled = floor(v * AQV_MSRCR_HIST_SCALE + AQV_MSRCR_HIST_OFFSET);
  if (!(scaled >= 0.0)) return 0u;
  if (scaled >= float(AQV_MSRCR_HIST_BINS - 1)) return uint(AQV_MSRCR_HIST_BINS - 1);
  return uint(scaled);
}

// reference::balance_level: (q + 0.5 - lo) * 255 / (hi + 1 - lo) rounded half up, in integers.
uint balance_level(uint q, uint lo, uint hi) {
  if (q <= lo) q = lo;
  if (q >= hi) q = hi;
  const uint den = hi + 1u - lo;
  const uint level = ((2u * (q - lo) + 1u) * 255u + den) / (2u * den);
  return min(level, 255u);
}

// reference::gain_offset_level: nearbyint (ties to even) of gain * v + offset, clamped.
uint gain_offset_level(float v) {
  precise float y = roundEven(pc.gain * v + pc.offset);
  precise float clamped = clamp(y, 0.0, 255.0);
  return uint(clamped);
}

void main() {
  const uint w = item_index();
  if (w >= pc.items) return;
  uint lo[3], hi[3];
  if (MODE == uint(AQV_MSRCR_OUTPUT_BALANCE))
    for (uint c = 0u; c < C; ++c) {
      lo[c] = bound_at(2u * c);
      hi[c] = bound_at(2u * c + 1u);
    }
  // Byte j = 4w + k is channel c of pixel (x, y); one division for the first byte, then increments.
  const uint j0 = 4u * w;
  uint pixel = j0 / C;
  uint c = j0 - pixel * C;
  uint y = pixel / pc.width;
  uint x = pixel - y * pc.width;
  uint word = 0u;
  for (uint k = 0u; k < 4u; ++k) {
    if (j0 + k >= pc.out_bytes) break;
    const float v = retinex_at(c * pc.plane_size + x * pc.padded_height + y);
    uint level;
    if (MODE == uint(AQV_MSRCR_OUTPUT_BALANCE)) level = balance_level(balance_bin(v), lo[c], hi[c]);
    else level = gain_offset_level(v);
    word |= level << (8u * k);
    if (++c == C) {
      c = 0u;
      if (++x == pc.width) {
        x = 0u;
        ++y;
      }
    }
  }
  out_words[w] = word;
}
