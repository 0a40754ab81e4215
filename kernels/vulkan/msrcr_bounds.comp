// MSRCR step 4 (balance output): the bounds [lo, hi] of each channel from its histogram, as
// reference::balance_bounds: lo (hi) is the smallest bin whose inclusive cumulative count exceeds rank_lo
// (rank_hi). One workgroup per channel: each invocation sums a chunk of bins, a workgroup prefix sum
// over the chunk totals finds the one chunk holding each rank, and that invocation walks its chunk.
// The workgroup size (constant 0) is a power of two <= 256 that divides the bin count.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "msrcr_abi.h"

layout(local_size_x_id = AQV_MSRCR_SPEC_LOCAL_SIZE) in;

layout(push_constant) uniform Push { AQV_MSRCR_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

layout(std430, binding = AQV_MSRCR_BINDING_HISTOGRAM) readonly buffer Histogram { uint histogram[]; };
layout(std430, binding = AQV_MSRCR_BINDING_BOUNDS) writeonly buffer Bounds { uint bounds[]; };  // [c][lo, hi]

shared uint partial[256];

void main() {
  const uint c = gl_WorkGroupID.x;
  const uint t = gl_LocalInvocationID.x;
  const uint lanes = gl_WorkGroupSize.x;
  const uint chunk = uint(AQV_MSRCR_HIST_BINS) / lanes;
  const uint base = c * uint(AQV_MSRCR_HIST_BINS) + t * chunk;
  uint count = 0u;
  for (uint b = 0u; b < chunk; ++b) count += histogram[base + b];
  partial[t] = count;
  barrier();
  // Inclusive prefix sum over the chunk totals (Hillis-Steele); every invocation reaches every barrier.
  for (uint step = 1u; step < lanes; step <<= 1) {
    const uint add = t >= step ? partial[t - step] : 0u;
    barrier();
    partial[t] += add;
    barrier();
  }
  const uint inclusive = partial[t];
  const uint exclusive = inclusive - count;
  for (uint which = 0u; which < 2u; ++which) {
    const uint rank = which == 0u ? pc.rank_lo : pc.rank_hi;
    if (exclusive <= rank && rank < inclusive) {
      uint cumulative = exclusive;
      for (uint b = 0u; b < chunk; ++b) {
        cumulative += histogram[base + b];
        if (cumulative > rank) {
          bounds[2u * c + which] = t * chunk + b;
          break;
        }
      }
    }
  }
}
