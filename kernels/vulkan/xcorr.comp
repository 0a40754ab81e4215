// Batched cross-correlation (reference::cross_correlate), depthwise or up-channel. One workgroup per
// output tile (TILE_W x 4 TILE_ROWS outputs) of OB output planes of one map (depthwise: OB = 1); each
// output invocation computes 4 outputs down one column for each of the OB planes. It walks the
// template column by column with the 4 search values of the current rows in a register window, so one
// search read feeds 4 x OB multiply-adds and one template read 4 (the template read is the same for the
// whole slice). Up-channel sums over the channels: the workgroup's SPLIT slices of invocations take
// channels c = slice, slice + SPLIT, ... and their partial sums are added in slice order at the end --
// a fixed order, so results do not change from run to run.
// The maps are read straight from the storage buffers, not staged in shared memory: neighbouring
// invocations read neighbouring floats (coalesced on GPUs, served by their caches), and on lavapipe a
// shared-memory staging pass measured 2-5x slower than these direct reads (docs/numerics.md).
// Summation order (any order is within the contract: reference/xcorr.hpp): per slice, over its channels,
// template columns j, then rows i; then over the slices. Multiply-adds may be fused: a fused or a separate
// multiply-add is exact on integer-valued inputs with sums below 2^24 (so those outputs equal the
// reference's bits), and within the 1.5e-4 relative tolerance otherwise; hence no `precise` here.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "xcorr_abi.h"

layout(local_size_x_id = AQV_XCORR_SPEC_LOCAL_SIZE) in;
layout(constant_id = AQV_XCORR_SPEC_MODE) const uint MODE = AQV_XCORR_MODE_DEPTHWISE;  // AQV_XCORR_MODE_*
layout(constant_id = AQV_XCORR_SPEC_TEMPLATE_H) const uint TH = 1;          // template height
layout(constant_id = AQV_XCORR_SPEC_TEMPLATE_W) const uint TW = 1;          // template width
layout(constant_id = AQV_XCORR_SPEC_TILE_W) const uint TILE_W = 1;          // output columns per tile (invocations across)
layout(constant_id = AQV_XCORR_SPEC_TILE_ROWS) const uint TILE_ROWS = 1;    // invocation rows per tile (4 output rows each)
layout(constant_id = AQV_XCORR_SPEC_PLANES_PER_GROUP) const uint OB = 1;    // output planes per workgroup (up-channel)
layout(constant_id = AQV_XCORR_SPEC_SPLIT) const uint SPLIT = 1;            // channel slices (up-channel)
layout(constant_id = AQV_XCORR_SPEC_SHARED_FLOATS) const uint SHARED_FLOATS = 1;

const uint R = 4u;  // output rows per invocation: one vec4
const uint TILE_H = TILE_ROWS * R;
const uint TEMPLATE_FLOATS = TH * TW;
const uint OUT_THREADS = TILE_W * TILE_ROWS;  // invocations of one slice

layout(push_constant) uniform Push { AQV_XCORR_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

layout(std430, binding = AQV_XCORR_BINDING_TEMPLATE) readonly buffer Template { float templ[]; };
layout(std430, binding = AQV_XCORR_BINDING_SEARCH) readonly buffer Search { float search[]; };
layout(std430, binding = AQV_XCORR_BINDING_OUTPUT) writeonly buffer Output { float result[]; };

shared float partial[SHARED_FLOATS];  // the slices' sums (SPLIT > 1)

void main() {
  const uint g = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
  if (g >= pc.groups) return;  // the whole workgroup: no barrier is skipped by part of it
  // Workgroup g: tile `tile` of planes o0 .. o0 + OB - 1 of map n.
  const uint plane_group = g / pc.tiles_per_plane, tile = g - plane_group * pc.tiles_per_plane;
  const uint n = plane_group / pc.plane_groups, o0 = (plane_group - n * pc.plane_groups) * OB;
  const uint tile_y = tile / pc.tiles_x;
  const uint lid = gl_LocalInvocationID.x;
  const uint slice = lid / OUT_THREADS, ot = lid - slice * OUT_THREADS;
  const uint tx = ot % TILE_W, ty = (ot / TILE_W) * R;
  const uint x = (tile - tile_y * pc.tiles_x) * TILE_W + tx, y = tile_y * TILE_H + ty;

  // Depthwise: output plane o correlates channel o with kernel o. Up-channel: channel c with kernel o*C + c.
  // Invocations past the output read clamped positions (in the maps) and store nothing.
  const uint channels = MODE == uint(AQV_XCORR_MODE_UP_CHANNEL) ? pc.channels : 1u;
  const uint search_plane = pc.search_h * pc.search_w;
  // between planes o, o + 1
  const uint kernel_stride = MODE == uint(AQV_XCORR_MODE_UP_CHANNEL) ? pc.channels * TEMPLATE_FLOATS : TEMPLATE_FLOATS;
  const uint template_base = n * pc.template_map_floats + o0 * kernel_stride;
  const uint search_base =
      (n * pc.channels + (MODE == uint(AQV_XCORR_MODE_UP_CHANNEL) ? 0u : o0)) * search_plane + min(x, pc.out_w - 1u);
  const uint last_row = pc.search_h - 1u;

  vec4 acc[OB];
  for (uint b = 0u; b < OB; ++b) acc[b] = vec4(0.0);
  const uint planes_here = min(OB, pc.out_channels - o0);

  for (uint c = slice; c < channels; c += SPLIT) {
    const uint s = search_base + c * search_plane;
    const uint t = template_base + c * TEMPLATE_FLOATS;
    for (uint j = 0u; j < TW; ++j) {
      // col holds search rows y + i .. y + i + 3 of column x + j while template row i is applied.
      vec4 col = vec4(0.0, search[s + min(y, last_row) * pc.search_w + j], search[s + min(y + 1u, last_row) * pc.search_w + j],
                      search[s + min(y + 2u, last_row) * pc.search_w + j]);
      for (uint i = 0u; i < TH; ++i) {
        col = vec4(col.yzw, search[s + min(y + i + 3u, last_row) * pc.search_w + j]);
        for (uint b = 0u; b < OB; ++b) acc[b] += templ[t + min(b, planes_here - 1u) * kernel_stride + i * TW + j] * col;
      }
    }
  }

  if (SPLIT > 1u) {
    // Slice 0 adds the other slices' partial sums, in slice order.
    for (uint b = 0u; b < OB; ++b)
      for (uint k = 0u; k < R; ++k) partial[(lid * OB + b) * R + k] = acc[b][k];
    barrier();
    if (slice == 0u)
      for (uint p = 1u; p < SPLIT; ++p)
        for (uint b = 0u; b < OB; ++b) {
          const uint at = ((p * OUT_THREADS + ot) * OB + b) * R;
          acc[b] += vec4(partial[at], partial[at + 1u], partial[at + 2u], partial[at + 3u]);
        }
  }
  if (slice != 0u || x >= pc.out_w) return;
  for (uint b = 0u; b < planes_here; ++b) {
    const uint out_base = (n * pc.out_channels + o0 + b) * pc.out_h * pc.out_w + x;
    for (uint k = 0u; k < R; ++k)
      if (y + k < pc.out_h) result[out_base + (y + k) * pc.out_w] = acc[b][k];
  }
}
