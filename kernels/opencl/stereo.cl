/* Semi-global matching on OpenCL C 1.2, bit for bit reference::census_transform ..
 * reference::select_disparities (reference/stereo_sgm.cpp): integer arithmetic only. Built by
 * host/src/opencl/cl_stereo.cpp with -cl-std=CL1.2 and
 *   AQV_SGM_ND  num_disparities, 1 .. AQV_STEREO_MAX_DISPARITIES (constant trip counts, private vectors)
 * Layouts, for P = width x height pixels:
 *   census  four planes of P uints: left word 0, left word 1, right word 0, right word 1 (planes, so that
 *           16 neighbouring right pixels are one vector load)
 *   costs   [y][x][d] uchar with a per-pixel stride of NDV = ND rounded up to 16 (the bytes past ND are 0)
 *   sums    [y][x][d] ushort, the same stride (the values past ND are never read)
 * The path costs and sums run along d in ushort16 vectors: PoCL turns them into SIMD instructions on one
 * core, while its work-items (path lines, pixels) spread over the cores. */
#include "stereo_constants.h"

#ifndef AQV_SGM_ND
#define AQV_SGM_ND 64
#endif
#if AQV_SGM_ND < 1 || AQV_SGM_ND > AQV_STEREO_MAX_DISPARITIES
#error "AQV_SGM_ND out of range"
#endif

#define ND AQV_SGM_ND
#define NDV ((ND + 15) / 16 * 16)
#define CHUNKS (NDV / 16)
/* A path cost past either end of the disparity axis: never wins the d -+ 1 term (PAD + P1 < 2^16), and
 * is above every real path cost (<= AQV_CENSUS_BITS + AQV_STEREO_MAX_P2), so it never is the minimum. */
#define PAD ((ushort)0x7fff)
#define LANES ((ushort16)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15))
/* Unaligned vector loads and stores of global memory. PoCL 3.1 builds vload16 / vstore16 of uchar and
 * ushort from one element at a time (the kernels' machine code showed vpinsrw / vpextrd / byte stores
 * instead of one vmovdqu); a dereference of an element-aligned vector type is one instruction. Clang (PoCL
 * and most OpenCL compilers) takes the typedef's smaller alignment; anything else gets vload / vstore. */
#if defined(__clang__)
typedef uchar16 __attribute__((aligned(1))) aqv_uchar16_u;
typedef ushort16 __attribute__((aligned(2))) aqv_ushort16_u;
typedef uint16 __attribute__((aligned(4))) aqv_uint16_u;
#define LOAD_UC16(p) (*(global const aqv_uchar16_u*)(p))
#define LOAD_PRIVATE_UC16(p) (*(private const aqv_uchar16_u*)(p))
#define LOAD_US16(p) (*(global const aqv_ushort16_u*)(p))
#define LOAD_UI16(p) (*(global const aqv_uint16_u*)(p))
#define STORE_UC16(v, p) (*(global aqv_uchar16_u*)(p) = (v))
#define STORE_US16(v, p) (*(global aqv_ushort16_u*)(p) = (v))
#define STORE_UI16(v, p) (*(global aqv_uint16_u*)(p) = (v))
#else
#define LOAD_UC16(p) vload16(0, (global const uchar*)(p))
#define LOAD_PRIVATE_UC16(p) vload16(0, (private const uchar*)(p))
#define LOAD_US16(p) vload16(0, (global const ushort*)(p))
#define LOAD_UI16(p) vload16(0, (global const uint*)(p))
#define STORE_UC16(v, p) vstore16((v), 0, (global uchar*)(p))
#define STORE_US16(v, p) vstore16((v), 0, (global ushort*)(p))
#define STORE_UI16(v, p) vstore16((v), 0, (global uint*)(p))
#endif

/* The census words w0, w1 of 16 pixels: ROW(dy) points at the pixels' row dy (-3 .. 3), x - 4 .. x + 19
 * readable, and LOAD loads 16 bytes. */
#define AQV_CENSUS16(ROW, LOAD, w0, w1)                                                            \
  do {                                                                                             \
    const uchar16 centre = LOAD(ROW(0));                                                           \
    int bit = 0;                                                                                   \
    for (int dy = -AQV_CENSUS_HALF_HEIGHT; dy <= AQV_CENSUS_HALF_HEIGHT; ++dy)                     \
      for (int dx = -AQV_CENSUS_HALF_WIDTH; dx <= AQV_CENSUS_HALF_WIDTH; ++dx) {                   \
        if (dx == 0 && dy == 0) continue;                                                          \
        const uint16 darker = as_uint16(convert_int16(LOAD(ROW(dy) + dx) < centre)); /* all ones */ \
        if (bit < 32) w0 |= darker & (uint16)(1u << bit);                                          \
        else w1 |= darker & (uint16)(1u << (bit - 32));                                            \
        ++bit;                                                                                     \
      }                                                                                            \
  } while (0)

/* One work-item per 16 pixels of a row of either image (the left image's first): the 62 neighbour
 * comparisons of the 9x7 window into the pixels' two census planes, one vector per neighbour. Away from
 * the left and right edges straight from the image (rows are clamped); at the edges, or in a short last
 * segment, from a copy of the window with its columns clamped (one pixel at a time, the edge segments took
 * most of PoCL's census time: 3 of 29 segments at 450 px). */
kernel void stereo_census(global const uchar* restrict left, global const uchar* restrict right, global uint* restrict census,
                          int w, int h) {
  const int x0 = 16 * (int)get_global_id(0), y = (int)get_global_id(1), image = (int)get_global_id(2);
  if (x0 >= w || y >= h) return;
  global const uchar* grey = image == 0 ? left : right;
  const size_t pixels = (size_t)w * (size_t)h, p = (size_t)y * (size_t)w + (size_t)x0;
  global uint* word0 = census + (size_t)(2 * image) * pixels + p;
  global uint* word1 = word0 + pixels;
  uint16 w0 = (uint16)0u, w1 = (uint16)0u;
  if (x0 >= AQV_CENSUS_HALF_WIDTH && x0 + 16 + AQV_CENSUS_HALF_WIDTH <= w) {
#define AQV_IMAGE_ROW(dy) (grey + (size_t)clamp(y + (dy), 0, h - 1) * (size_t)w + (size_t)x0)
    AQV_CENSUS16(AQV_IMAGE_ROW, LOAD_UC16, w0, w1);
#undef AQV_IMAGE_ROW
    STORE_UI16(w0, word0);
    STORE_UI16(w1, word1);
  } else {
#define AQV_SPAN (16 + 2 * AQV_CENSUS_HALF_WIDTH)
    uchar window[(2 * AQV_CENSUS_HALF_HEIGHT + 1) * AQV_SPAN];
    for (int r = 0; r <= 2 * AQV_CENSUS_HALF_HEIGHT; ++r) {
      global const uchar* row = grey + (size_t)clamp(y + r - AQV_CENSUS_HALF_HEIGHT, 0, h - 1) * (size_t)w;
      for (int i = 0; i < AQV_SPAN; ++i) window[r * AQV_SPAN + i] = row[clamp(x0 - AQV_CENSUS_HALF_WIDTH + i, 0, w - 1)];
    }
#define AQV_WINDOW_ROW(dy) (window + ((dy) + AQV_CENSUS_HALF_HEIGHT) * AQV_SPAN + AQV_CENSUS_HALF_WIDTH)
    AQV_CENSUS16(AQV_WINDOW_ROW, LOAD_PRIVATE_UC16, w0, w1);
#undef AQV_WINDOW_ROW
#undef AQV_SPAN
    uint words0[16], words1[16];
    vstore16(w0, 0, words0);
    vstore16(w1, 0, words1);
    for (int k = 0; k < 16 && x0 + k < w; ++k) {
      word0[k] = words0[k];
      word1[k] = words1[k];
    }
  }
}

/* popcount(a) + popcount(b) per lane in plain vector arithmetic (PoCL's vector popcount runs lane by
 * lane): bit counts per byte of each word (at most 8), added (at most 16 per byte), then summed over the
 * four bytes. */
uint16 hamming16(uint16 a, uint16 b) {
  a = a - ((a >> 1) & (uint16)0x55555555u);
  b = b - ((b >> 1) & (uint16)0x55555555u);
  a = (a & (uint16)0x33333333u) + ((a >> 2) & (uint16)0x33333333u);
  b = (b & (uint16)0x33333333u) + ((b >> 2) & (uint16)0x33333333u);
  const uint16 bytes = ((a + (a >> 4)) & (uint16)0x0f0f0f0fu) + ((b + (b >> 4)) & (uint16)0x0f0f0f0fu);
  return (bytes * (uint16)0x01010101u) >> 24;
}

/* The costs of one left pixel: NDV bytes. A chunk of 16 disparities whose right pixels are all inside
 * the row is one pair of vector loads of the right planes (x - md - d falls as d rises, so the lanes are
 * reversed); a chunk at the image's left edge goes one disparity at a time. */
void pixel_costs(global const uint* census, global uchar* costs, int x, int y, int w, int h, int md, uint outside_cost) {
  const size_t pixels = (size_t)w * (size_t)h, p = (size_t)y * (size_t)w + (size_t)x;
  const uint l0 = census[p], l1 = census[pixels + p];
  global const uint* r0 = census + 2 * pixels + (size_t)y * (size_t)w;
  global const uint* r1 = r0 + pixels;
  global uchar* c = costs + p * NDV;
  for (int d0 = 0; d0 < NDV; d0 += 16) {
    const int last = x - md - d0 - 15;  /* the right pixel of lane 15 */
    if (last >= 0 && d0 + 16 <= ND) {
      const uint16 rev = (uint16)(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
      const uint16 a = shuffle(LOAD_UI16(r0 + last), rev), b = shuffle(LOAD_UI16(r1 + last), rev);
      STORE_UC16(convert_uchar16(hamming16(a ^ (uint16)l0, b ^ (uint16)l1)), c + d0);
    } else {
      /* Scalar: vectorised, this loop became masked vector loads, which ran at a fraction of the speed
       * of the plain ones on the EPYC (perf: 60 % of the cost kernel's time on the image's left edge). */
#if defined(__clang__)
#pragma clang loop vectorize(disable)
#endif
      for (int k = 0; k < 16; ++k) {
        const int d = d0 + k, xr = x - md - d;
        uint cost = d < ND ? outside_cost : 0u;
        if (d < ND && xr >= 0) cost = popcount(l0 ^ r0[xr]) + popcount(l1 ^ r1[xr]);
        c[d] = (uchar)cost;
      }
    }
  }
}

/* One work-item per 16 left pixels of a row: their cost vectors. (A loop over the pixels inside the
 * work-item keeps the vector code per pixel as written.) */
kernel void stereo_costs(global const uint* restrict census, global uchar* restrict costs, int w, int h, int md,
                         uint outside_cost) {
  const int x0 = 16 * (int)get_global_id(0), y = (int)get_global_id(1);
  if (x0 >= w || y >= h) return;
  const int x_end = min(x0 + 16, w);
  for (int x = x0; x < x_end; ++x) pixel_costs(census, costs, x, y, w, h, md, outside_cost);
}

ushort hmin16(ushort16 v) {
  const ushort8 a = min(v.lo, v.hi);
  const ushort4 b = min(a.lo, a.hi);
  const ushort2 e = min(b.lo, b.hi);
  return min(e.x, e.y);
}

/* The costs along one path direction r = (dx, dy), reference::path_costs, written into the sums (the
 * first direction, accumulate 0) or added to them: one work-item per path line (a row for horizontal r, a
 * column for vertical r, and for a diagonal each of the w + h - 1 lines that start on the image's entry
 * row or column), walking it with the previous pixel's path costs L in private memory. Every pixel is on
 * one line of a direction, so each sum is touched once per dispatch: no atomics, no barriers. L lives at
 * [1, ND] of a vector padded with PAD on both sides, so that L(d - 1) and L(d + 1) are plain loads. */
kernel void stereo_paths(global const uchar* restrict costs, global const uchar* restrict grey, global ushort* restrict sums,
                         int w, int h, int dx, int dy, uint lines, uint p1, uint p2, uint p2_gradient, uint accumulate) {
  const uint line = (uint)get_global_id(0);
  if (line >= lines) return;
  int x, y;
  if (dy == 0) {
    x = dx > 0 ? 0 : w - 1;
    y = (int)line;
  } else if (dx == 0) {
    x = (int)line;
    y = dy > 0 ? 0 : h - 1;
  } else if (line < (uint)w) {
    x = (int)line;
    y = dy > 0 ? 0 : h - 1;
  } else {
    const int j = (int)line - w + 1; /* 1 .. h - 1 along the entry column */
    x = dx > 0 ? 0 : w - 1;
    y = dy > 0 ? j : h - 1 - j;
  }
  ushort buf_a[NDV + 2], buf_b[NDV + 2];
  private ushort* cur = buf_a;
  private ushort* nxt = buf_b;
  buf_a[0] = buf_b[0] = PAD;
  buf_a[NDV + 1] = buf_b[NDV + 1] = PAD;
  const ushort16 phantom_pad = (ushort16)PAD;
  const short16 phantom = (LANES + (ushort16)(NDV - 16)) >= (ushort16)ND;  /* lanes of the last chunk past ND */
  size_t p = (size_t)y * (size_t)w + (size_t)x;
  /* The first pixel: L = C. */
  ushort16 least = (ushort16)0xffff;
  for (int k = 0; k < CHUNKS; ++k) {
    ushort16 v = convert_ushort16(vload16(k, costs + p * NDV));
    if (k == CHUNKS - 1) v = select(v, phantom_pad, phantom);
    vstore16(v, 0, cur + 1 + 16 * k);
    global ushort* s = sums + p * NDV + 16 * k;
    vstore16(accumulate ? vload16(0, s) + v : v, 0, s);
    least = min(least, v);
  }
  ushort m = hmin16(least);
  const ushort16 p1v = (ushort16)(ushort)p1;
  for (;;) {
    const size_t q = p;
    x += dx;
    y += dy;
    if (x < 0 || x >= w || y < 0 || y >= h) break;
    p = (size_t)y * (size_t)w + (size_t)x;
    uint pen = p2;
    if (p2_gradient > 0u) {
      const uint step = abs((int)grey[p] - (int)grey[q]);
      pen = max(p1, p2 * p2_gradient / (p2_gradient + step));
    }
    const ushort16 mv = (ushort16)m, jump = (ushort16)(ushort)(m + pen);
    global const uchar* c = costs + p * NDV;
    global ushort* s = sums + p * NDV;
    least = (ushort16)0xffff;
    for (int k = 0; k < CHUNKS; ++k) {
      const ushort16 below = vload16(0, cur + 16 * k), here = vload16(0, cur + 16 * k + 1), above = vload16(0, cur + 16 * k + 2);
      const ushort16 best = min(min(here, min(below, above) + p1v), jump);
      ushort16 v = convert_ushort16(vload16(k, c)) + best - mv;
      if (k == CHUNKS - 1) v = select(v, phantom_pad, phantom);
      vstore16(v, 0, nxt + 16 * k + 1);
      vstore16(accumulate ? vload16(k, s) + v : v, k, s);
      least = min(least, v);
    }
    m = hmin16(least);
    private ushort* t = cur;
    cur = nxt;
    nxt = t;
  }
}

/* One work-item per left pixel: reference::select_disparities step by step. The winners are one min over
 * (cost << 8 | d) (d < 256), which keeps the smallest d of equal costs; the right pixel's winner reads
 * the same sums along the diagonal S((xr + md + d), d). */
kernel void stereo_select(global const ushort* restrict sums, global short* restrict disparity, int w, int h, int md,
                          uint uniqueness, int lr_max_diff, uint subpixel) {
  const int x = (int)get_global_id(0), y = (int)get_global_id(1);
  if (x >= w || y >= h) return;
  const size_t p = (size_t)y * (size_t)w + (size_t)x;
  global const ushort* s = sums + p * NDV;
  uint packed = 0xffffffffu;
  for (int d = 0; d < ND; ++d) packed = min(packed, ((uint)s[d] << 8) | (uint)d);
  const int best = (int)(packed & 0xffu);
  const uint smin = packed >> 8;
  short result = (short)AQV_STEREO_INVALID;
  bool valid = true;
  if (uniqueness > 0u) {
    const uint bound = smin * 100u, scale = 100u - uniqueness;
    int found = 0;
    for (int d = 0; d < ND; ++d) found |= ((d < best - 1) | (d > best + 1)) & ((uint)s[d] * scale < bound);
    valid = found == 0;
  }
  if (valid && lr_max_diff >= 0) {
    const int xr = x - (md + best);
    if (xr >= 0) {
      global const ushort* row = sums + (size_t)y * (size_t)w * NDV;
      const int count = min(ND, w - xr - md);  /* the d whose left pixel xr + md + d is inside */
      uint right = 0xffffffffu;
      for (int d = 0; d < count; ++d) right = min(right, ((uint)row[(size_t)(xr + md + d) * NDV + (size_t)d] << 8) | (uint)d);
      if ((int)abs(best - (int)(right & 0xffu)) > lr_max_diff) valid = false;
    }
  }
  if (valid) {
    int offset = 0;
    if (subpixel && best > 0 && best + 1 < ND) {
      const int a = s[best - 1], b = s[best + 1];
      const int e = max(a + b - 2 * (int)smin, 1);
      /* floor((16 (a - b) + e) / (2 e)) as the reference computes it: a non-negative dividend 32 e larger. */
      offset = (int)((uint)(16 * (a - b) + e + 32 * e) / (uint)(2 * e)) - 16;
    }
    result = (short)(AQV_STEREO_SUBPIXEL_SCALE * (md + best) + offset);
  }
  disparity[p] = result;
}

/* ---- CPU devices (PoCL): the paths in two sweeps, as host/src/cpu/cpu_stereo.cpp walks them ----
 * The per-line kernel above gives a CPU device only w + h - 1 lines per direction and reads and writes
 * the whole 16-bit sum volume once per direction (8 passes over 21.6 MB at 450x375 / 64): measured on
 * PoCL 3.1 (2 cores) 9-19 ms per direction, 124 ms in all. Here one work-item per sweep walks the image
 * row by row: the forward sweep (rows down, pixels left to right) carries the paths (1,0), (0,1), (1,1)
 * and (-1,1); the backward sweep the mirrored four. Only the previous row's path costs are kept, every
 * path of a sweep is updated in one pass over the disparities (the costs loaded once, the sum stored
 * once), and each sweep writes a sum volume of its own, so the two work-groups run on two cores at once
 * and the selection adds the two volumes: 5.6-7.5 ms for all 8 paths on the same PoCL (best and median of
 * 20). Two work-items would starve a GPU, which keeps stereo_paths. With AQV_SGM_PATHS 4 a sweep carries
 * only its horizontal and vertical path. Unsigned 16-bit sums in any order are the reference's sums (they
 * never wrap). */
#ifndef AQV_SGM_PATHS
#define AQV_SGM_PATHS 8
#endif
#if AQV_SGM_PATHS == 8
#define VPATHS 3 /* (0, s), (s, s), (-s, s): the paths that come from the previous row */
#else
#define VPATHS 1
#endif
/* A stored path-cost vector: [PAD, L(0) .. L(NDV - 1), PAD, min over d of L, unused to a 16-byte end]. */
#define RS (NDV + 8)
#define SWEEP_SLOTS(w) ((size_t)(3 + 2 * VPATHS * (w)))

/* One step of a path at one pixel, chunk k: L(p) from the previous pixel's stored vector q (RS layout). */
ushort16 path_chunk(global const ushort* q, int k, ushort16 c, ushort16 p1v, ushort16 mv, ushort16 jump) {
  const ushort16 below = LOAD_US16(q + 16 * k), here = LOAD_US16(q + 16 * k + 1), above = LOAD_US16(q + 16 * k + 2);
  ushort16 v = c + min(min(here, min(below, above) + p1v), jump) - mv;
#if ND % 16 != 0
  if (k == CHUNKS - 1) v = select(v, (ushort16)PAD, (LANES + (ushort16)(NDV - 16)) >= (ushort16)ND);
#endif
  return v;
}

/* Global size 2 (the sweeps), one work-item per work-group. `scratch`: SWEEP_SLOTS(w) vectors of RS
 * ushorts per sweep: a first-pixel vector (zeros between PADs, min 0: L = C + min(0, PAD + P1, P2) - 0 = C),
 * two for the horizontal path (this pixel, the previous one) and two rows of VPATHS x w for the paths
 * from the previous row (this row, the previous one). */
kernel void stereo_sweeps(global const uchar* restrict costs, global const uchar* restrict grey, global ushort* restrict forward_sums,
                          global ushort* restrict backward_sums, global ushort* restrict scratch, int w, int h, uint p1, uint p2,
                          uint p2_gradient) {
  const int sweep = (int)get_global_id(0);
  if (sweep > 1) return;
  const int s = sweep == 0 ? 1 : -1;
  global ushort* sums = sweep == 0 ? forward_sums : backward_sums;
  global ushort* slots = scratch + (size_t)sweep * SWEEP_SLOTS(w) * RS;
  for (size_t i = 0; i < SWEEP_SLOTS(w); ++i) {
    global ushort* v = slots + i * RS;
    v[0] = PAD;
    v[NDV + 1] = PAD;
    v[NDV + 2] = 0;
  }
  global ushort* zero = slots;
  for (int d = 0; d < NDV; ++d) zero[1 + d] = 0;
  global ushort* horizontal = slots + RS;
  global ushort* rows = slots + 3 * RS; /* rows[b][v][x] at ((b * VPATHS + v) * w + x) * RS */
  /* P2 by intensity step (reference::path_costs): a table, not a division per path and pixel. */
  ushort penalty[256];
  for (uint step = 0; step < 256; ++step)
    penalty[step] = (ushort)(p2_gradient > 0u ? max(p1, p2 * p2_gradient / (p2_gradient + step)) : p2);
  const ushort16 p1v = (ushort16)(ushort)p1;
  const int qdx[3] = {0, s, -s}; /* q = (x - qdx, y - s) */
  /* The loops over paths and chunks are unrolled so that the per-path vectors stay in registers (rolled,
   * they lived on the stack: PoCL sweeps, best of 20, 13.3 -> 9.9 ms). */
  for (int n = 0; n < h; ++n) {
    const int y = sweep == 0 ? n : h - 1 - n;
    const int cur = n & 1, before = cur ^ 1;
    global const uchar* g = grey + (size_t)y * (size_t)w;
    global const uchar* g_prev = grey + (size_t)(n > 0 ? y - s : y) * (size_t)w;
    for (int m = 0; m < w; ++m) {
      const int x = sweep == 0 ? m : w - 1 - m;
      const size_t p = (size_t)y * (size_t)w + (size_t)x;
      const int centre = g[x];
      global const ushort* q[1 + VPATHS];
      global ushort* o[1 + VPATHS];
      ushort16 mv[1 + VPATHS], jump[1 + VPATHS], least[1 + VPATHS];
      q[0] = m > 0 ? horizontal + (size_t)((m - 1) & 1) * RS : zero;
      o[0] = horizontal + (size_t)(m & 1) * RS;
      {
        const ushort qm = q[0][NDV + 2];
        mv[0] = (ushort16)qm;
        jump[0] = (ushort16)(ushort)(qm + (m > 0 ? penalty[abs(centre - (int)g[x - s])] : (ushort)0));
      }
      #pragma unroll
      for (int v = 0; v < VPATHS; ++v) {
        const int qx = x - qdx[v];
        const bool inside = n > 0 && qx >= 0 && qx < w;
        q[1 + v] = inside ? rows + ((size_t)(before * VPATHS + v) * (size_t)w + (size_t)qx) * RS : zero;
        o[1 + v] = rows + ((size_t)(cur * VPATHS + v) * (size_t)w + (size_t)x) * RS;
        const ushort qm = q[1 + v][NDV + 2];
        mv[1 + v] = (ushort16)qm;
        jump[1 + v] = (ushort16)(ushort)(qm + (inside ? penalty[abs(centre - (int)g_prev[qx])] : (ushort)0));
      }
      #pragma unroll
      for (int v = 0; v <= VPATHS; ++v) least[v] = (ushort16)0xffff;
      global const uchar* c = costs + p * NDV;
      global ushort* sum = sums + p * NDV;
      #pragma unroll
      for (int k = 0; k < CHUNKS; ++k) {
        const ushort16 ck = convert_ushort16(LOAD_UC16(c + 16 * k));
        ushort16 total = (ushort16)0;
        #pragma unroll
        for (int v = 0; v <= VPATHS; ++v) {
          const ushort16 l = path_chunk(q[v], k, ck, p1v, mv[v], jump[v]);
          STORE_US16(l, o[v] + 1 + 16 * k);
          least[v] = min(least[v], l);
          total += l;
        }
        STORE_US16(total, sum + 16 * k);
      }
      #pragma unroll
      for (int v = 0; v <= VPATHS; ++v) o[v][NDV + 2] = hmin16(least[v]);
    }
  }
}

/* The cost volume for stereo_sweeps, one work-item per row (work-groups of one on a CPU device). */
kernel void stereo_costs_rows(global const uint* restrict census, global uchar* restrict costs, int w, int h, int md,
                              uint outside_cost) {
  const int y = (int)get_global_id(0);
  if (y >= h) return;
  for (int x = 0; x < w; ++x) pixel_costs(census, costs, x, y, w, h, md, outside_cost);
}

/* S(i) of the two sweeps' volumes. */
uint sum_at(global const ushort* a, global const ushort* b, size_t i) { return (uint)(ushort)(a[i] + b[i]); }

/* The selection after stereo_sweeps, one work-item per row (work-groups of one on a CPU device): as
 * stereo_select, from the sum of the two volumes, in ushort16 vectors along d: the minimum, the first d
 * holding it (= the smallest d of equal costs), the minimum away from d* -+ 1 for the uniqueness test. */
kernel void stereo_select_rows(global const ushort* restrict forward_sums, global const ushort* restrict backward_sums,
                               global short* restrict disparity, int w, int h, int md, uint uniqueness, int lr_max_diff,
                               uint subpixel) {
  const int y = (int)get_global_id(0);
  if (y >= h) return;
  const short16 phantom = (LANES + (ushort16)(NDV - 16)) >= (ushort16)ND; /* lanes of the last chunk past ND */
  for (int x = 0; x < w; ++x) {
    const size_t p = (size_t)y * (size_t)w + (size_t)x;
    global const ushort* a = forward_sums + p * NDV;
    global const ushort* b = backward_sums + p * NDV;
    ushort16 sv[CHUNKS];
    ushort16 least = (ushort16)0xffff;
    for (int k = 0; k < CHUNKS; ++k) {
      ushort16 v = LOAD_US16(a + 16 * k) + LOAD_US16(b + 16 * k);
      if (k == CHUNKS - 1) v = select(v, (ushort16)0xffff, phantom);
      sv[k] = v;
      least = min(least, v);
    }
    const ushort smin = hmin16(least);
    ushort16 first = (ushort16)0xffff;
    for (int k = 0; k < CHUNKS; ++k) first = min(first, select((ushort16)0xffff, LANES + (ushort16)(ushort)(16 * k), sv[k] == (ushort16)smin));
    const int best = hmin16(first);
    short result = (short)AQV_STEREO_INVALID;
    bool valid = true;
    if (uniqueness > 0u) {
      ushort16 far = (ushort16)0xffff;
      for (int k = 0; k < CHUNKS; ++k) {
        const short16 d = convert_short16(LANES) + (short16)(short)(16 * k);
        far = min(far, select(sv[k], (ushort16)0xffff, (d >= (short16)(short)(best - 1)) & (d <= (short16)(short)(best + 1))));
      }
      const ushort f = hmin16(far); /* 0xffff: no such d (every sum is below it: 8 x 8062 at most) */
      valid = f == (ushort)0xffff || (uint)f * (100u - uniqueness) >= (uint)smin * 100u;
    }
    if (valid && lr_max_diff >= 0) {
      const int xr = x - (md + best);
      if (xr >= 0) {
        const size_t row = (size_t)y * (size_t)w * NDV;
        const int count = min(ND, w - xr - md); /* the d whose left pixel xr + md + d is inside */
        uint right = 0xffffffffu;
        for (int d = 0; d < count; ++d) right = min(right, (sum_at(forward_sums, backward_sums, row + (size_t)(xr + md + d) * NDV + (size_t)d) << 8) | (uint)d);
        if ((int)abs(best - (int)(right & 0xffu)) > lr_max_diff) valid = false;
      }
    }
    if (valid) {
      int offset = 0;
      if (subpixel && best > 0 && best + 1 < ND) {
        const int sa = (int)sum_at(a, b, (size_t)(best - 1)), sb = (int)sum_at(a, b, (size_t)(best + 1));
        const int e = max(sa + sb - 2 * (int)smin, 1);
        offset = (int)((uint)(16 * (sa - sb) + e + 32 * e) / (uint)(2 * e)) - 16; /* as stereo_select */
      }
      result = (short)(AQV_STEREO_SUBPIXEL_SCALE * (md + best) + offset);
    }
    disparity[p] = result;
  }
}
