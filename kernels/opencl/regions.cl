/* Mask post-processing on OpenCL C 1.2: region of interest, 3x3 morphology (reference/morphology.cpp) and
 * 8-connected regions (reference/regions.cpp), integers only, so that masks and regions are the
 * reference's. Built by host/src/opencl/cl_regions.cpp with -cl-std=CL1.2 and these macros:
 *   AQV_VEC  lanes of the morphology passes (1, 2, 4, 8 or 16): adjacent columns of a row
 *   AQV_SEG  pixels per work-item, a multiple of AQV_VEC: a work-item (x, y) owns the row segment
 *            [x * AQV_SEG, x * AQV_SEG + AQV_SEG) of row y (1 on GPUs; several vectors on CPU devices,
 *            which run a work-group as a loop on one core)
 *   AQV_RUN  the longest piece (below), a multiple of AQV_SEG: AQV_SEG on CPU devices, a few tens of
 *            pixels on GPUs, where a piece's first work-item scans the piece
 * Images are tightly packed bytes, flat index i = y * w + x; w * h < 2^32 - 1 (checked on the host).
 *
 * Labelling is union-find over the flat indices with atomic_min (Playne & Hawick 2018): every root is the
 * smallest index of its tree, so when the merge has finished the root of a region is its first pixel in
 * raster order, the reference's canonical order, whatever order the atomics ran in. A "piece" is a run
 * of 255 pixels of a row cut at every multiple of AQV_RUN: regions_init points all of a piece at its
 * first pixel and gives that pixel the piece's own statistics, regions_merge links each piece to the row
 * above with one union per run of the row above that it touches (8-connectivity), regions_stats adds
 * every piece whose first pixel is no longer a root into its root's statistics, regions_compact writes
 * a record per root with area >= min_area, and (RegionParams::mask_min_area only) regions_filter clears
 * the 255 pixels of the roots with area < min_area from the mask. The statistics of pixel i use the record layout of
 * region_constants.h at stats + i * words; only roots' entries are ever read. Background pixels get the
 * label AQV_NO_LABEL, so regions_compact depends on the labels and statistics alone and can run again
 * after the mask has changed. */
#include "region_constants.h"

#ifndef AQV_VEC
#define AQV_VEC 1
#endif
#ifndef AQV_SEG
#define AQV_SEG AQV_VEC
#endif
#ifndef AQV_RUN
#define AQV_RUN AQV_SEG
#endif
#if AQV_SEG % AQV_VEC != 0 || AQV_RUN % AQV_SEG != 0
#error "AQV_SEG must be a multiple of AQV_VEC, AQV_RUN a multiple of AQV_SEG"
#endif

#define AQV_NO_LABEL 0xFFFFFFFFu
#define AQV_FOREGROUND 255

#define AQV_CAT_(a, b) a##b
#define AQV_CAT(a, b) AQV_CAT_(a, b)
#if AQV_VEC == 1
typedef uchar ucharv;
#define AQV_VLOAD(p) (*(p))
#define AQV_VSTORE(v, p) (*(p) = (v))
#elif AQV_VEC == 2 || AQV_VEC == 4 || AQV_VEC == 8 || AQV_VEC == 16
typedef AQV_CAT(uchar, AQV_VEC) ucharv;
#define AQV_VLOAD(p) AQV_CAT(vload, AQV_VEC)(0, (p))
#define AQV_VSTORE(v, p) AQV_CAT(vstore, AQV_VEC)((v), 0, (p))
#else
#error "AQV_VEC must be 1, 2, 4, 8 or 16"
#endif

/* ---------------------------------------------------------------------------------------------------- */
/* Region of interest and morphology                                                                    */

/* mask &= roi in place, for masks without morphology (otherwise the first pass applies the roi). */
kernel void regions_roi(global uchar* mask, global const uchar* roi, uint w, uint h) {
  const uint x0 = (uint)get_global_id(0) * AQV_SEG, y = (uint)get_global_id(1);
  if (x0 >= w || y >= h) return;
  const uint end = min(x0 + AQV_SEG, w);
  const size_t row = (size_t)y * w;
  for (uint x = x0; x < end; ++x) mask[row + x] &= roi[row + x];
}

/* One 3x3 pass src -> dst. Neighbours outside the image are ignored (the centre pixel is always inside,
 * so starting from the identity of the operation, 255 for the minimum and 0 for the maximum, is the same).
 * With a roi every sample is src & roi: the roi is applied before the first pass. The vector path takes
 * AQV_VEC outputs whose whole 3-column neighbourhood lies inside the row, the scalar path the others. */
#define AQV_DEFINE_MORPH(name, OP, IDENTITY, SAMPLE, ROI_PARAM)                                                \
  kernel void name(global const uchar* src, ROI_PARAM global uchar* dst, uint w, uint h) {                     \
    const uint x0 = (uint)get_global_id(0) * AQV_SEG, y = (uint)get_global_id(1);                              \
    if (x0 >= w || y >= h) return;                                                                             \
    const uint end = min(x0 + AQV_SEG, w);                                                                     \
    const uint y_lo = y > 0 ? y - 1 : 0, y_hi = min(y + 1, h - 1);                                             \
    for (uint x = x0; x < end; x += AQV_VEC) {                                                                 \
      if (x >= 1 && x + AQV_VEC < w) {                                                                         \
        ucharv v = (ucharv)(IDENTITY);                                                                         \
        for (uint yy = y_lo; yy <= y_hi; ++yy) {                                                               \
          const size_t i = (size_t)yy * w + x;                                                                 \
          v = OP(v, OP(SAMPLE(i - 1), OP(SAMPLE(i), SAMPLE(i + 1))));                                          \
        }                                                                                                      \
        AQV_VSTORE(v, dst + (size_t)y * w + x);                                                                \
      } else {                                                                                                 \
        const uint lanes_end = min(x + AQV_VEC, end);                                                          \
        for (uint xl = x; xl < lanes_end; ++xl) {                                                              \
          const uint x_lo = xl > 0 ? xl - 1 : 0, x_hi = min(xl + 1, w - 1);                                    \
          uchar v = (uchar)(IDENTITY);                                                                         \
          for (uint yy = y_lo; yy <= y_hi; ++yy)                                                               \
            for (uint xx = x_lo; xx <= x_hi; ++xx) v = OP(v, AQV_SCALAR_##SAMPLE((size_t)yy * w + xx));        \
          dst[(size_t)y * w + xl] = v;                                                                         \
        }                                                                                                      \
      }                                                                                                        \
    }                                                                                                          \
  }

/* Typed so that the scalar (AQV_VEC 1) form stays uchar rather than the int of uchar & uchar. */
inline ucharv masked_lanes(global const uchar* src, global const uchar* roi, size_t i) {
  const ucharv v = AQV_VLOAD(src + i) & AQV_VLOAD(roi + i);
  return v;
}

#define AQV_PLAIN(i) AQV_VLOAD(src + (i))
#define AQV_MASKED(i) masked_lanes(src, roi, (i))
#define AQV_SCALAR_AQV_PLAIN(i) src[i]
#define AQV_SCALAR_AQV_MASKED(i) (uchar)(src[i] & roi[i])
#define AQV_NO_ROI
#define AQV_WITH_ROI global const uchar* roi,

AQV_DEFINE_MORPH(regions_erode, min, 255, AQV_PLAIN, AQV_NO_ROI)
AQV_DEFINE_MORPH(regions_dilate, max, 0, AQV_PLAIN, AQV_NO_ROI)
AQV_DEFINE_MORPH(regions_erode_roi, min, 255, AQV_MASKED, AQV_WITH_ROI)
AQV_DEFINE_MORPH(regions_dilate_roi, max, 0, AQV_MASKED, AQV_WITH_ROI)

/* ---------------------------------------------------------------------------------------------------- */
/* Union-find                                                                                           */

/* The root of i's tree. Labels only ever decrease and always name a pixel of the same region, so a stale
 * read still leads towards the root; volatile: other work-items link trees while this one walks. */
inline uint find_root(volatile global uint* label, uint i) {
  uint parent = label[i];
  while (parent != i) {
    i = parent;
    parent = label[i];
  }
  return i;
}

/* Joins the trees of a and b: the larger root is linked under the smaller with atomic_min. When the
 * atomic finds that the larger one has meanwhile been linked elsewhere (old != it), that link has just been
 * replaced, so the join goes on with its old parent in its place and no link is lost. */
inline void unite(volatile global uint* label, uint a, uint b) {
  for (;;) {
    a = find_root(label, a);
    b = find_root(label, b);
    if (a == b) return;
    if (a > b) {
      const uint t = a;
      a = b;
      b = t;
    }
    const uint old = atomic_min(&label[b], a);
    if (old == b) return;
    b = old;
  }
}

/* Pieces: the runs of 255 pixels of a row cut at every multiple of AQV_RUN. All pixels of a piece are
 * in one region; one union, one find and one set of atomics serve the whole piece. */
#define AQV_IS_FG(i) (mask[i] == AQV_FOREGROUND)
#define AQV_PIECE_START(x, i) (AQV_IS_FG(i) && ((x) % AQV_RUN == 0 || !AQV_IS_FG((i) - 1)))

/* The last x of the piece that starts at x (row index i). */
inline uint piece_last(global const uchar* mask, uint x, size_t i, uint w) {
  while (x + 1 < w && (x + 1) % AQV_RUN != 0 && AQV_IS_FG(i + 1)) {
    ++x;
    ++i;
  }
  return x;
}

/* The first x of the piece that holds the 255 pixel x (row index i). */
inline uint piece_first(global const uchar* mask, uint x, size_t i) {
  while (x % AQV_RUN != 0 && AQV_IS_FG(i - 1)) {
    --x;
    --i;
  }
  return x;
}

/* The statistics of one piece, x in [x_first, x_last] of row y, as the entry of its first pixel. */
inline void store_piece(global uint* s, uint x_first, uint x_last, uint y) {
  const uint length = x_last - x_first + 1u;
  /* (first + last) * length is even: an exact sum of the x. */
  const ulong sum_x = ((ulong)x_first + (ulong)x_last) * (ulong)length / 2ul;
  const ulong sum_y = (ulong)y * (ulong)length;
  s[AQV_REGION_AREA] = length;
  s[AQV_REGION_X0] = x_first;
  s[AQV_REGION_Y0] = y;
  s[AQV_REGION_X1] = x_last;
  s[AQV_REGION_Y1] = y;
  s[AQV_REGION_SUM_X_LO] = (uint)sum_x;
  s[AQV_REGION_SUM_X_HI] = (uint)(sum_x >> 32);
  s[AQV_REGION_SUM_Y_LO] = (uint)sum_y;
  s[AQV_REGION_SUM_Y_HI] = (uint)(sum_y >> 32);
}

/* A 64-bit add as two 32-bit atomics: the carry out of the low word goes into the high word. */
inline void atomic_add_wide(global uint* lo, global uint* hi, ulong v) {
  const uint v_lo = (uint)v, v_hi = (uint)(v >> 32);
  const uint old = atomic_add(lo, v_lo);
  const uint carry = old > 0xFFFFFFFFu - v_lo ? 1u : 0u;
  if (v_hi + carry != 0u) atomic_add(hi, v_hi + carry);
}

/* Pieces of one row, x in [x_first, x_last], `area` pixels in all, whose x sum to sum_x. */
inline void atomic_add_row_sum(global uint* s, uint area, uint x_first, uint x_last, uint y, ulong sum_x) {
  atomic_add(&s[AQV_REGION_AREA], area);
  atomic_min(&s[AQV_REGION_X0], x_first);
  atomic_max(&s[AQV_REGION_X1], x_last);
  atomic_min(&s[AQV_REGION_Y0], y);
  atomic_max(&s[AQV_REGION_Y1], y);
  atomic_add_wide(&s[AQV_REGION_SUM_X_LO], &s[AQV_REGION_SUM_X_HI], sum_x);
  atomic_add_wide(&s[AQV_REGION_SUM_Y_LO], &s[AQV_REGION_SUM_Y_HI], (ulong)y * (ulong)area);
}

/* Labels: a piece's pixels point at its first pixel, background pixels get AQV_NO_LABEL; the first pixel
 * of each piece holds the piece's statistics. Counts the 255 pixels into counters[FOREGROUND], summed
 * per work-group first. Every work-item reaches the barriers, inside the image or not. */
kernel void regions_init(global const uchar* mask, global uint* label, global uint* stats, global uint* counters,
                         uint w, uint h) {
  local uint group_foreground;
  if (get_local_id(0) == 0 && get_local_id(1) == 0) group_foreground = 0;
  barrier(CLK_LOCAL_MEM_FENCE);
  const uint x0 = (uint)get_global_id(0) * AQV_SEG, y = (uint)get_global_id(1);
  uint foreground = 0;
  if (x0 < w && y < h) {
    const uint end = min(x0 + AQV_SEG, w);
    const size_t row = (size_t)y * w;
    uint first = 0; /* x of the current piece's first pixel */
    for (uint x = x0; x < end; ++x) {
      const size_t i = row + x;
      if (!AQV_IS_FG(i)) {
        label[i] = AQV_NO_LABEL;
        continue;
      }
      ++foreground;
      if (AQV_PIECE_START(x, i)) {
        first = x;
        store_piece(stats + i * AQV_REGION_RECORD_WORDS, x, piece_last(mask, x, i, w), y);
      } else if (x == x0) {
        first = piece_first(mask, x, i); /* a piece that began in a segment to the left */
      }
      label[i] = (uint)(row + first);
    }
  }
  if (foreground) atomic_add(&group_foreground, foreground);
  barrier(CLK_LOCAL_MEM_FENCE);
  if (get_local_id(0) == 0 && get_local_id(1) == 0 && group_foreground)
    atomic_add(&counters[AQV_REGION_COUNTER_FOREGROUND], group_foreground);
}

/* Links every piece to its 8-connected neighbours in the row above and to the piece of the same run to
 * its left. For a run of pixels x in [a, b] the pixels above that touch it are [a - 1, b + 1]; one union
 * per run of 255 pixels there is enough, since the pieces of a run are linked to each other. So a piece
 * start unites with the first pixel of [x - 1, x + 1] above and every pixel x + 1 above that starts a run;
 * a piece that continues a run instead unites with the pixel to its left, whose piece has covered the
 * pixels above up to x. Every other pixel unites only with x + 1 above when a run starts there. */
kernel void regions_merge(global const uchar* mask, volatile global uint* label, uint w, uint h) {
  const uint x0 = (uint)get_global_id(0) * AQV_SEG, y = (uint)get_global_id(1);
  if (x0 >= w || y >= h) return;
  const uint end = min(x0 + AQV_SEG, w);
  const size_t row = (size_t)y * w;
  const int has_above = y > 0;
  global const uchar* above = mask + (row - (has_above ? w : 0));
#define AQV_ABOVE(x) (has_above && (x) < w && above[x] == AQV_FOREGROUND)
  for (uint x = x0; x < end; ++x) {
    const uint i = (uint)(row + x);
    if (!AQV_IS_FG(i)) continue;
    if (AQV_PIECE_START(x, i)) {
      if (x > 0 && AQV_IS_FG(i - 1)) {
        unite(label, i - 1, i);
      } else {
        if (x > 0 && AQV_ABOVE(x - 1)) unite(label, i - w - 1, i);
        if (AQV_ABOVE(x) && !(x > 0 && AQV_ABOVE(x - 1))) unite(label, i - w, i);
      }
    }
    if (AQV_ABOVE(x + 1) && !AQV_ABOVE(x)) unite(label, i - w + 1, i);
  }
#undef AQV_ABOVE
}

/* Adds each piece whose first pixel is no longer a root into its root's statistics, and points that first
 * pixel straight at the root (safe now: the merge is over, every writer writes the true root). Pieces in
 * a row of one work-item often share a root (a region crossing the segment several times): they are
 * summed privately and go out in one set of atomics per change of root. */
kernel void regions_stats(global const uchar* mask, global uint* label, global uint* stats, uint w, uint h) {
  const uint x0 = (uint)get_global_id(0) * AQV_SEG, y = (uint)get_global_id(1);
  if (x0 >= w || y >= h) return;
  const uint end = min(x0 + AQV_SEG, w);
  const size_t row = (size_t)y * w;
  /* Scalars rather than a struct: PoCL ran this kernel several times slower with the sums in a private struct. */
  uint pending_root = AQV_NO_LABEL, pending_area = 0, pending_x0 = 0, pending_x1 = 0;
  ulong pending_sum_x = 0;
#define AQV_FLUSH_PENDING()                                                                             \
  atomic_add_row_sum(stats + (size_t)pending_root * AQV_REGION_RECORD_WORDS, pending_area, pending_x0,  \
                     pending_x1, y, pending_sum_x)
  for (uint x = x0; x < end; ++x) {
    const size_t i = row + x;
    if (!AQV_PIECE_START(x, i)) continue;
    const uint start = (uint)i;
    const uint last = piece_last(mask, x, i, w);
    const uint root = find_root(label, start);
    if (root == start) continue;
    label[start] = root;
    if (root != pending_root) {
      if (pending_root != AQV_NO_LABEL) AQV_FLUSH_PENDING();
      pending_root = root;
      pending_area = 0;
      pending_x0 = x;
      pending_sum_x = 0;
    }
    const uint length = last - x + 1u;
    pending_area += length;
    pending_x1 = last;
    pending_sum_x += ((ulong)x + (ulong)last) * (ulong)length / 2ul;
  }
  if (pending_root != AQV_NO_LABEL) AQV_FLUSH_PENDING();
#undef AQV_FLUSH_PENDING
}

/* One record per root with area >= min_area, in slots taken with atomic_inc; the counter goes on
 * counting past `capacity` so that the host can see how many records a larger download needs.
 * `counters`: AQV_REGION_COUNTER_WORDS counters, then the `capacity` records (one download). */
kernel void regions_compact(global const uint* label, global const uint* stats, global uint* counters,
                            uint capacity, uint min_area, uint w, uint h) {
  global uint* records = counters + AQV_REGION_COUNTER_WORDS;
  const uint x0 = (uint)get_global_id(0) * AQV_SEG, y = (uint)get_global_id(1);
  if (x0 >= w || y >= h) return;
  const uint end = min(x0 + AQV_SEG, w);
  const size_t row = (size_t)y * w;
  for (uint x = x0; x < end; ++x) {
    const uint i = (uint)(row + x);
    if (label[i] != i) continue;
    global const uint* s = stats + (size_t)i * AQV_REGION_RECORD_WORDS;
    if (s[AQV_REGION_AREA] < min_area) continue;
    const uint slot = atomic_inc(&counters[AQV_REGION_COUNTER_REGIONS]);
    if (slot >= capacity) continue;
    global uint* r = records + (size_t)slot * AQV_REGION_RECORD_WORDS;
    r[AQV_REGION_ROOT] = i;
    for (int k = AQV_REGION_AREA; k < AQV_REGION_RECORD_WORDS; ++k) r[k] = s[k];
  }
}

/* RegionParams::mask_min_area, after regions_stats: every labelled (255) pixel whose root has area <
 * min_area becomes 0. Only 255 pixels have labels (the mask has not changed since regions_init), so
 * the labels of the other pixels (0, 127, ...), which stay as they are, are not read. A pixel's label is
 * its piece's first pixel, which regions_stats pointed at the root; pixels next to each other mostly
 * share a piece, so the last label's verdict is reused. Labels and statistics are only read, so
 * regions_compact gives the same records before or after. */
kernel void regions_filter(global uchar* mask, global const uint* label, global const uint* stats, uint min_area,
                           uint w, uint h) {
  const uint x0 = (uint)get_global_id(0) * AQV_SEG, y = (uint)get_global_id(1);
  if (x0 >= w || y >= h) return;
  const uint end = min(x0 + AQV_SEG, w);
  const size_t row = (size_t)y * w;
  uint last_label = AQV_NO_LABEL;
  int last_small = 0;
  for (uint x = x0; x < end; ++x) {
    const size_t i = row + x;
    if (!AQV_IS_FG(i)) continue;
    const uint l = label[i];
    if (l != last_label) {
      last_label = l;
      uint root = l;
      for (uint parent = label[root]; parent != root; parent = label[root]) root = parent;
      last_small = stats[(size_t)root * AQV_REGION_RECORD_WORDS + AQV_REGION_AREA] < min_area;
    }
    if (last_small) mask[i] = 0;
  }
}
