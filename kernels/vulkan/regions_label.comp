// Mask post-processing steps 2-6: 8-connected regions of the 255 pixels of the (processed) mask, as
// reference::connected_regions reports them, by union-find over a label plane (labels[i] = parent of
// pixel i = y*w + x; a root is its own parent). Every link goes from a larger root to a smaller index
// (atomicMin), so each tree's root is its region's smallest raster index, its first pixel, whichever
// way the atomics race: the result is deterministic. The STEP constant picks the step:
//  0 init:    a row is cut into segments of SEGMENT pixels, one invocation each; every run of
//             foreground pixels in a segment is linked to its first pixel (background gets NO_LABEL), and
//             the statistics of that first pixel, the only possible root, are cleared;
//  1 merge:   each run unites with the runs of the row above that touch it (8-connectivity: columns
//             first-1 .. last+1) and with the run it continues from the segment on its left;
//  2 stats:   each run adds its area, bounds and coordinate sums to its root's statistics (runs of one
//             segment with the same root are added once), and every workgroup adds its foreground count;
//  3 compact: one invocation per pixel; every root with area >= min_area takes a record slot (counter
//             AQV_REGION_COUNTER_REGIONS, which counts on past the capacity) and writes its record;
//  4 filter:  (RegionParams::mask_min_area only) one invocation per uint32 word (4 pixels) of the mask,
//             bound as the target: every labelled (255) pixel whose root has area < min_area becomes 0.
//             Runs after stats, reads the labels and statistics only (never writes them), so compact's
//             result, before or after, is the same; pixels that are not 255 have no label and stay.
// Working on runs instead of pixels does one union per touching pair of runs instead of four per pixel,
// and one set of statistics atomics per run instead of one per pixel (large regions share a root, so
// per-pixel atomics would all hit a few addresses).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "region_constants.h"
#include "regions_abi.h"

layout(local_size_x_id = AQV_REGIONS_SPEC_LOCAL_SIZE) in;
layout(constant_id = AQV_REGIONS_SPEC_SEGMENT) const uint SEGMENT = 32;  // pixels of a row per invocation of steps 0-2
layout(constant_id = AQV_REGIONS_SPEC_STEP) const uint STEP = AQV_REGIONS_STEP_INIT;  // AQV_REGIONS_STEP_*

layout(push_constant) uniform Push { AQV_REGIONS_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

// The mask (the source binding of the morphology passes).
layout(std430, binding = AQV_REGIONS_BINDING_SOURCE) readonly buffer Mask { uint mask_words[]; };  // u8, tight rows
// The mask again, written by the filter step alone (the other steps leave it alone).
layout(std430, binding = AQV_REGIONS_BINDING_TARGET) buffer Target { uint target_words[]; };        // u8, tight rows
// Read non-atomically while other invocations link trees (merge): coherent.
layout(std430, binding = AQV_REGIONS_BINDING_LABELS) coherent buffer Labels { uint labels[]; };    // [y*w + x]
layout(std430, binding = AQV_REGIONS_BINDING_STATS) buffer Stats { uint stats[]; };               // [root][STAT_WORDS]
layout(std430, binding = AQV_REGIONS_BINDING_RESULTS) buffer Results { uint results[]; };         // counters, then records

const uint NO_LABEL = 0xffffffffu;  // background; never a pixel index (pixels < 2^32 - 1)
// A root's statistics are the words of its record after AQV_REGION_ROOT, in the record's order.
const uint STAT_WORDS = uint(AQV_REGION_RECORD_WORDS) - 1u;

uint item_index() {
  return (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
}

uint stat_index(uint root, int word) { return root * STAT_WORDS + uint(word - 1); }

bool foreground(uint i) { return ((mask_words[i >> 2] >> ((i & 3u) * 8u)) & 0xffu) == 255u; }

uint find_root(uint i) {
  uint parent = labels[i];
  while (parent != i) {
    i = parent;
    parent = labels[i];
  }
  return i;
}

// Playne & Hawick (2018): link the larger root under the smaller one; when another invocation has
// linked it first (atomicMin returns another parent), unite with that parent instead.
void unite(uint a, uint b) {
  for (;;) {
    a = find_root(a);
    b = find_root(b);
    if (a == b) return;
    if (a > b) {
      const uint t = a;
      a = b;
      b = t;
    }
    const uint old = atomicMin(labels[b], a);
    if (old == b) return;
    b = old;
  }
}

void init_segment(uint row, uint x_begin, uint x_end) {
  uint run_start = NO_LABEL;
  for (uint x = x_begin; x < x_end; ++x) {
    const uint i = row + x;
    if (!foreground(i)) {
      run_start = NO_LABEL;
      labels[i] = NO_LABEL;
      continue;
    }
    if (run_start == NO_LABEL) {
      run_start = i;
      stats[stat_index(i, AQV_REGION_AREA)] = 0u;
      stats[stat_index(i, AQV_REGION_X0)] = 0xffffffffu;
      stats[stat_index(i, AQV_REGION_Y0)] = 0xffffffffu;
      stats[stat_index(i, AQV_REGION_X1)] = 0u;
      stats[stat_index(i, AQV_REGION_Y1)] = 0u;
      stats[stat_index(i, AQV_REGION_SUM_X_LO)] = 0u;
      stats[stat_index(i, AQV_REGION_SUM_X_HI)] = 0u;
      stats[stat_index(i, AQV_REGION_SUM_Y_LO)] = 0u;
      stats[stat_index(i, AQV_REGION_SUM_Y_HI)] = 0u;
    }
    labels[i] = run_start;
  }
}

void merge_segment(uint y, uint row, uint x_begin, uint x_end) {
  uint x = x_begin;
  while (x < x_end) {
    if (!foreground(row + x)) {
      ++x;
      continue;
    }
    const uint first = x;
    while (x < x_end && foreground(row + x)) ++x;
    const uint last = x - 1u;
    const uint start = row + first;
    if (first == x_begin && first > 0u && foreground(start - 1u)) unite(start, start - 1u);
    if (y > 0u) {
      // One union per run of the row above, at its first pixel in [first - 1, last + 1].
      const uint above = row - pc.width;
      const uint u_first = first > 0u ? first - 1u : 0u, u_last = min(last + 1u, pc.width - 1u);
      bool previous = false;
      for (uint u = u_first; u <= u_last; ++u) {
        const bool on = foreground(above + u);
        if (on && !previous) unite(start, above + u);
        previous = on;
      }
    }
  }
}

// stats[word], stats[word + 1] += (lo, hi) as one 64-bit integer: the low word's carry goes to the high one.
void add_wide(uint root, int word, uint lo, uint hi) {
  const uint old = atomicAdd(stats[stat_index(root, word)], lo);
  const uint high = hi + (old > 0xffffffffu - lo ? 1u : 0u);
  if (high != 0u) atomicAdd(stats[stat_index(root, word + 1)], high);
}

void add_runs(uint root, uint y, uint area, uint x0, uint x1, uint sum_x_lo, uint sum_x_hi) {
  atomicAdd(stats[stat_index(root, AQV_REGION_AREA)], area);
  atomicMin(stats[stat_index(root, AQV_REGION_X0)], x0);
  atomicMin(stats[stat_index(root, AQV_REGION_Y0)], y);
  atomicMax(stats[stat_index(root, AQV_REGION_X1)], x1);
  atomicMax(stats[stat_index(root, AQV_REGION_Y1)], y);
  add_wide(root, AQV_REGION_SUM_X_LO, sum_x_lo, sum_x_hi);
  uint sum_y_hi, sum_y_lo;
  umulExtended(y, area, sum_y_hi, sum_y_lo);
  add_wide(root, AQV_REGION_SUM_Y_LO, sum_y_lo, sum_y_hi);
}

// Returns the segment's foreground pixels.
uint stats_segment(uint y, uint row, uint x_begin, uint x_end) {
  uint root = NO_LABEL, area = 0u, x0 = 0u, x1 = 0u, sum_x_lo = 0u, sum_x_hi = 0u, count = 0u;
  uint x = x_begin;
  while (x < x_end) {
    if (!foreground(row + x)) {
      ++x;
      continue;
    }
    const uint first = x;
    while (x < x_end && foreground(row + x)) ++x;
    const uint length = x - first;
    const uint run_root = find_root(row + first);
    if (run_root != root) {
      if (root != NO_LABEL) add_runs(root, y, area, x0, x1, sum_x_lo, sum_x_hi);
      root = run_root;
      area = 0u;
      x0 = first;
      sum_x_lo = 0u;
      sum_x_hi = 0u;
    }
    area += length;
    x1 = x - 1u;
    count += length;
    // The run's x sum, first * length + length * (length - 1) / 2, in 64 bits (rows may be wide).
    uint run_hi, run_lo, carry;
    umulExtended(first, length, run_hi, run_lo);
    run_lo = uaddCarry(run_lo, length * (length - 1u) / 2u, carry);
    run_hi += carry;
    sum_x_lo = uaddCarry(sum_x_lo, run_lo, carry);
    sum_x_hi += run_hi + carry;
  }
  if (root != NO_LABEL) add_runs(root, y, area, x0, x1, sum_x_lo, sum_x_hi);
  return count;
}

void compact(uint i) {
  if (labels[i] != i) return;  // not a root, or background
  const uint area = stats[stat_index(i, AQV_REGION_AREA)];
  if (area < pc.min_area) return;
  const uint slot = atomicAdd(results[AQV_REGION_COUNTER_REGIONS], 1u);
  if (slot >= pc.capacity) return;  // the host sees the count and collects again with more room
  const uint record = uint(AQV_REGION_COUNTER_WORDS) + slot * uint(AQV_REGION_RECORD_WORDS);
  results[record + uint(AQV_REGION_ROOT)] = i;
  for (int word = AQV_REGION_AREA; word < AQV_REGION_RECORD_WORDS; ++word)
    results[record + uint(word)] = stats[stat_index(i, word)];
}

// One word of the mask: pixels i = 4w .. 4w + 3 (those below pc.pixels). Only 255 pixels have labels
// (the mask has not changed since init), so the labels of a word without one are not read. A pixel's
// label leads to its run's first pixel, that one to the root; pixels of a word mostly share a run, so
// the last label's verdict is reused.
void filter_word(uint w) {
  const uint word = target_words[w];
  const uint j0 = 4u * w;
  uint clear = 0u, last_label = NO_LABEL;
  bool last_small = false;
  for (uint k = 0u; k < 4u; ++k) {
    const uint i = j0 + k;
    if (i >= pc.pixels) break;
    if (((word >> (8u * k)) & 0xffu) != 255u) continue;  // 0, 127, ...: no region's
    const uint l = labels[i];
    if (l != last_label) {
      last_label = l;
      last_small = stats[stat_index(find_root(l), AQV_REGION_AREA)] < pc.min_area;
    }
    if (last_small) clear |= 0xffu << (8u * k);
  }
  if (clear != 0u) target_words[w] = word & ~clear;
}

shared uint group_foreground;

void main() {
  const uint t = item_index();
  if (STEP == uint(AQV_REGIONS_STEP_COMPACT)) {
    if (t < pc.items) compact(t);
    return;
  }
  if (STEP == uint(AQV_REGIONS_STEP_FILTER)) {
    if (t < pc.items) filter_word(t);
    return;
  }
  // Steps 0-2: invocation t takes segment t % segments_per_row of row t / segments_per_row.
  const uint y = t / pc.segments_per_row;
  const uint x_begin = (t - y * pc.segments_per_row) * SEGMENT;
  const uint x_end = min(x_begin + SEGMENT, pc.width);
  const uint row = y * pc.width;
  if (STEP == uint(AQV_REGIONS_STEP_INIT)) {
    if (t < pc.items) init_segment(row, x_begin, x_end);
  } else if (STEP == uint(AQV_REGIONS_STEP_MERGE)) {
    if (t < pc.items) merge_segment(y, row, x_begin, x_end);
  } else {
    // The workgroup's foreground count meets in shared memory: one global atomic per workgroup. Every
    // invocation reaches both barriers.
    if (gl_LocalInvocationIndex == 0u) group_foreground = 0u;
    barrier();
    const uint count = t < pc.items ? stats_segment(y, row, x_begin, x_end) : 0u;
    if (count != 0u) atomicAdd(group_foreground, count);
    barrier();
    if (gl_LocalInvocationIndex == 0u && group_foreground != 0u)
      atomicAdd(results[AQV_REGION_COUNTER_FOREGROUND], group_foreground);
  }
}
