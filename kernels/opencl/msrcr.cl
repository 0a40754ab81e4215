/* MSRCR on OpenCL C 1.2: the arithmetic of reference/msrcr.cpp and reference/box_blur.cpp, operation
 * for operation, so that the results are the reference's bits. Built by host/src/opencl/cl_msrcr.cpp
 * with -cl-std=CL1.2 and these specialisation macros:
 *   AQV_IN_CHANNELS        1 or 3: input bytes per pixel (B,G,R)
 *   AQV_CHANNELS           1 or 3: output channels = intensity planes
 *   AQV_SCALES             number of Gaussian scales S
 *   AQV_PASSES             extended-box passes per direction
 *   AQV_VEC                lanes per work-item (1, 2, 4, 8 or 16): adjacent columns in the box passes,
 *                          adjacent pixels of a row elsewhere. Float planes have rows padded to a
 *                          multiple of it; the padding holds 1.0f so every lane computes finite values
 *   AQV_UNROLL             vectors of AQV_VEC columns per work-item in the box passes (independent sums)
 *   AQV_FUSED_TRANSPOSE    1: the last box pass writes its output transposed (CPU devices: the lanes
 *                          scatter to rows that each receive a sequential stream); 0: it writes in place
 *                          and box_transpose, a tiled local-memory transpose, runs in between (GPUs)
 *   AQV_TILE               side of the box_transpose tile (work-group AQV_TILE x AQV_TILE)
 *   AQV_HIST_PARTS         0: one histogram per channel filled with global atomics (GPUs); P > 0: P
 *                          partial histograms per channel, each filled by one work-item without atomics
 *   AQV_BOUNDS_WG          work-group size of msrcr_bounds (a power of two dividing the bin count)
 *   AQV_OUTPUT_MODE        AQV_MSRCR_OUTPUT_BALANCE or AQV_MSRCR_OUTPUT_GAIN_OFFSET
 * The host builds without -cl-fast-relaxed-math and -cl-mad-enable, and contraction of a*b+c into
 * fma/mad is switched off below: floats see only correctly rounded add, sub and mul, in the reference's
 * order, lane by lane. No float division is used. */
#pragma OPENCL FP_CONTRACT OFF

#include "msrcr_constants.h"

#ifndef AQV_IN_CHANNELS
#define AQV_IN_CHANNELS 3
#endif
#ifndef AQV_CHANNELS
#define AQV_CHANNELS 3
#endif
#ifndef AQV_SCALES
#define AQV_SCALES 3
#endif
#ifndef AQV_PASSES
#define AQV_PASSES 3
#endif
#ifndef AQV_VEC
#define AQV_VEC 1
#endif
#ifndef AQV_UNROLL
#define AQV_UNROLL 1
#endif
#ifndef AQV_FUSED_TRANSPOSE
#define AQV_FUSED_TRANSPOSE 0
#endif
#ifndef AQV_TILE
#define AQV_TILE 16
#endif
#ifndef AQV_HIST_PARTS
#define AQV_HIST_PARTS 0
#endif
#ifndef AQV_BOUNDS_WG
#define AQV_BOUNDS_WG 256
#endif
#ifndef AQV_OUTPUT_MODE
#define AQV_OUTPUT_MODE AQV_MSRCR_OUTPUT_BALANCE
#endif

/* Offsets of the value tables in the one table buffer (reference::MsrcrTables, in order). */
#define AQV_TAB_LN_CELL 0
#define AQV_TAB_INV_CELL (AQV_TAB_LN_CELL + AQV_LOG_TABLE_SIZE)
#define AQV_TAB_LN_PIXEL (AQV_TAB_INV_CELL + AQV_LOG_TABLE_SIZE)
#define AQV_TAB_LN_ALPHA_PIXEL (AQV_TAB_LN_PIXEL + AQV_LN_PIXEL_TABLE_SIZE)
#define AQV_TAB_LN_SUM (AQV_TAB_LN_ALPHA_PIXEL + AQV_LN_PIXEL_TABLE_SIZE)

#define AQV_HIST_COPIES (AQV_HIST_PARTS > 0 ? AQV_HIST_PARTS : 1)

/* ---------------------------------------------------------------------------------------------------- */
/* Lane types: AQV_VEC lanes, or plain scalars when AQV_VEC is 1.                                        */

#define AQV_CAT_(a, b) a##b
#define AQV_CAT(a, b) AQV_CAT_(a, b)
#if AQV_VEC == 1
typedef float floatv;
typedef uint uintv;
typedef int intv;
#define AQV_VLOAD(p) (*(p))
#define AQV_VSTORE(v, p) (*(p) = (v))
#define AQV_AS_UINTV as_uint
#define AQV_AS_INTV as_int
#define AQV_AS_FLOATV as_float
#define AQV_CONVERT_FLOATV convert_float
#define AQV_CONVERT_UINTV convert_uint
#else
typedef AQV_CAT(float, AQV_VEC) floatv;
typedef AQV_CAT(uint, AQV_VEC) uintv;
typedef AQV_CAT(int, AQV_VEC) intv;
#define AQV_VLOAD(p) AQV_CAT(vload, AQV_VEC)(0, (p))
#define AQV_VSTORE(v, p) AQV_CAT(vstore, AQV_VEC)((v), 0, (p))
#define AQV_AS_UINTV AQV_CAT(as_uint, AQV_VEC)
#define AQV_AS_INTV AQV_CAT(as_int, AQV_VEC)
#define AQV_AS_FLOATV AQV_CAT(as_float, AQV_VEC)
#define AQV_CONVERT_FLOATV AQV_CAT(convert_float, AQV_VEC)
#define AQV_CONVERT_UINTV AQV_CAT(convert_uint, AQV_VEC)
#endif

/* The lane numbers 0 .. AQV_VEC - 1. */
#if AQV_VEC == 1
#define AQV_LANE_INDEX 0
#elif AQV_VEC == 2
#define AQV_LANE_INDEX ((intv)(0, 1))
#elif AQV_VEC == 4
#define AQV_LANE_INDEX ((intv)(0, 1, 2, 3))
#elif AQV_VEC == 8
#define AQV_LANE_INDEX ((intv)(0, 1, 2, 3, 4, 5, 6, 7))
#elif AQV_VEC == 16
#define AQV_LANE_INDEX ((intv)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15))
#else
#error "AQV_VEC must be 1, 2, 4, 8 or 16"
#endif

/* t[idx] lane by lane, built from components (no round trip through private memory). */
#if AQV_VEC == 1
#define AQV_GATHER(t, i) ((t)[(i)])
#elif AQV_VEC == 2
#define AQV_GATHER(t, i) ((floatv)((t)[(i).s0], (t)[(i).s1]))
#elif AQV_VEC == 4
#define AQV_GATHER(t, i) ((floatv)((t)[(i).s0], (t)[(i).s1], (t)[(i).s2], (t)[(i).s3]))
#elif AQV_VEC == 8
#define AQV_GATHER(t, i)                                                                                  \
  ((floatv)((t)[(i).s0], (t)[(i).s1], (t)[(i).s2], (t)[(i).s3], (t)[(i).s4], (t)[(i).s5], (t)[(i).s6], \
            (t)[(i).s7]))
#else
#define AQV_GATHER(t, i)                                                                                  \
  ((floatv)((t)[(i).s0], (t)[(i).s1], (t)[(i).s2], (t)[(i).s3], (t)[(i).s4], (t)[(i).s5], (t)[(i).s6], \
            (t)[(i).s7], (t)[(i).s8], (t)[(i).s9], (t)[(i).sa], (t)[(i).sb], (t)[(i).sc], (t)[(i).sd],  \
            (t)[(i).se], (t)[(i).sf]))
#endif
/* Signed 32-bit indices let the compiler use 32-bit-index gathers. */
inline floatv aqv_gather(global const float* t, uintv idx) {
  const intv i = AQV_AS_INTV(idx);
  return AQV_GATHER(t, i);
}

/* ---------------------------------------------------------------------------------------------------- */
/* Input bytes.                                                                                         */

/* The 8-bit value of output channel c of pixel x (grey path: reference::gray_of_bgr's integers). */
inline uint aqv_pixel(global const uchar* row, int x, int c) {
#if AQV_CHANNELS == 1 && AQV_IN_CHANNELS == 3
  (void)c;
  const uint b = row[3 * x], g = row[3 * x + 1], r = row[3 * x + 2];
  return (29u * b + 150u * g + 77u * r + 128u) >> 8;
#else
  return row[AQV_IN_CHANNELS * x + c];
#endif
}

/* Levels l = pixel + 1 of channel c for the lanes x0 .. x0 + AQV_VEC - 1 of a row; lanes at or beyond
 * `width` repeat the last pixel of the row (their results are never stored). */
#if AQV_VEC == 1
#define AQV_LEVELS(P) (P(0) + 1u)
#elif AQV_VEC == 2
#define AQV_LEVELS(P) ((uintv)(P(0), P(1)) + 1u)
#elif AQV_VEC == 4
#define AQV_LEVELS(P) ((uintv)(P(0), P(1), P(2), P(3)) + 1u)
#elif AQV_VEC == 8
#define AQV_LEVELS(P) ((uintv)(P(0), P(1), P(2), P(3), P(4), P(5), P(6), P(7)) + 1u)
#else
#define AQV_LEVELS(P)                                                                                 \
  ((uintv)(P(0), P(1), P(2), P(3), P(4), P(5), P(6), P(7), P(8), P(9), P(10), P(11), P(12), P(13), P(14), \
           P(15)) +                                                                                     \
   1u)
#endif
inline uintv aqv_levels(global const uchar* row, int x0, int width, int c) {
#if AQV_CHANNELS == 1 && AQV_IN_CHANNELS == 1 && AQV_VEC > 1
  if (x0 + AQV_VEC <= width) return AQV_CONVERT_UINTV(AQV_CAT(vload, AQV_VEC)(0, row + x0)) + 1u;
#endif
  if (x0 + AQV_VEC <= width) {
#define AQV_PIXEL_AT(k) aqv_pixel(row, x0 + (k), c)
    return AQV_LEVELS(AQV_PIXEL_AT);
#undef AQV_PIXEL_AT
  }
#define AQV_PIXEL_CLAMPED(k) aqv_pixel(row, min(x0 + (k), width - 1), c)
  return AQV_LEVELS(AQV_PIXEL_CLAMPED);
#undef AQV_PIXEL_CLAMPED
}

/* ---------------------------------------------------------------------------------------------------- */
/* Load: I = pixel + 1 per output channel, rows padded to `stride` with 1.0f.                           */

/* One work-item per (AQV_VEC columns, row); stride is a multiple of AQV_VEC. */
kernel void msrcr_load(global const uchar* input, global float* intensity, int width, int height, int stride,
                       int plane) {
  const int x0 = (int)get_global_id(0) * AQV_VEC, y = (int)get_global_id(1);
  if (x0 >= stride || y >= height) return;
  global const uchar* row = input + (size_t)y * (size_t)width * AQV_IN_CHANNELS;
  const size_t i = (size_t)y * (size_t)stride + (size_t)x0;
  const intv inside = (x0 + AQV_LANE_INDEX) < width;
  for (int c = 0; c < AQV_CHANNELS; ++c) {
    const floatv value = AQV_CONVERT_FLOATV(aqv_levels(row, x0, width, c));
    AQV_VSTORE(select((floatv)(1.0f), value, inside), intensity + (size_t)c * (size_t)plane + i);
  }
}

/* ---------------------------------------------------------------------------------------------------- */
/* Extended-box passes along columns (reference::box_pass_line, pinned order of operations).            */

/* reference::reflect101 */
inline long aqv_reflect101(long i, int n) {
  if (n == 1) return 0;
  if (i >= 0 && i < n) return i;
  if (i < 0 && i > -(long)n) return -i;                              /* one reflection below */
  if (i >= n && i < 2L * (long)n - 1) return 2L * (long)(n - 1) - i;  /* one reflection above */
  const long period = 2L * (long)(n - 1);
  long j = i % period;
  if (j < 0) j += period;
  return j < n ? j : period - j;
}

/* Stores the lanes of v (columns col .. col + valid - 1, valid >= 1) into the rows of a transposed
 * plane: lane k goes to p[k * tstride]. */
inline void aqv_store_transposed(floatv v, global float* p, size_t tstride, int valid) {
#if AQV_VEC == 1
  (void)tstride;
  (void)valid;
  *p = v;
#else
  float lanes[AQV_VEC];
  AQV_VSTORE(v, lanes);
  if (valid >= AQV_VEC) {
    for (int k = 0; k < AQV_VEC; ++k) p[(size_t)k * tstride] = lanes[k];
  } else {
    for (int k = 0; k < valid; ++k) p[(size_t)k * tstride] = lanes[k];
  }
#endif
}

/* Output sample i of vector u: in place, or transposed (only the lanes below `valid` columns). */
#define AQV_STORE_ROW(v, u, i) AQV_VSTORE((v), out + (size_t)(i) * st + (size_t)(u) * AQV_VEC)
#define AQV_STORE_TRANSPOSED(v, u, i)                                                                      \
  do {                                                                                                     \
    const int lanes_left = valid - (u) * AQV_VEC;                                                          \
    if (lanes_left > 0)                                                                                    \
      aqv_store_transposed((v), out + (size_t)(u) * AQV_VEC * tstride + (size_t)(i), tstride, lanes_left); \
  } while (0)

/* One pass down COUNT x AQV_VEC adjacent lines of n samples `stride` floats apart (COUNT independent
 * running sums, so the adds of one do not wait for another's):
 *   S = sum_{j=-r..r} x[m(j)] in increasing j;  for i > 0: S = (S + x[m(i+r)]) - x[m(i-r-1)];
 *   E = x[m(i-r-1)] + x[m(i+r+1)];  y[i] = (S + a*E) * inv.
 * The interior, where no index reflects, runs without index arithmetic. */
#define AQV_DEFINE_BOX_LINE(NAME, COUNT, STORE)                                                             \
  inline void NAME(global const float* in, global float* out, int n, int stride, int r, float a, float inv, \
                   size_t tstride, int valid) {                                                             \
    (void)tstride;                                                                                          \
    (void)valid;                                                                                            \
    const size_t st = (size_t)stride;                                                                       \
    floatv sum[COUNT];                                                                                      \
    _Pragma("unroll") for (int u = 0; u < COUNT; ++u) sum[u] = (floatv)(0.0f);                              \
    for (long j = -(long)r; j <= (long)r; ++j) {                                                            \
      global const float* row = in + (size_t)aqv_reflect101(j, n) * st;                                     \
      _Pragma("unroll") for (int u = 0; u < COUNT; ++u) sum[u] = sum[u] + AQV_VLOAD(row + u * AQV_VEC);     \
    }                                                                                                       \
    const int head_end = min(n, r + 1);                                                                     \
    const int tail_begin = max(head_end, n - r - 1);                                                        \
    int i = 0;                                                                                              \
    for (; i < head_end; ++i) {                                                                             \
      global const float* leaving_p = in + (size_t)aqv_reflect101((long)i - r - 1, n) * st;                 \
      global const float* entering_p = in + (size_t)aqv_reflect101((long)i + r, n) * st;                    \
      global const float* beyond_p = in + (size_t)aqv_reflect101((long)i + r + 1, n) * st;                  \
      _Pragma("unroll") for (int u = 0; u < COUNT; ++u) {                                                   \
        const floatv leaving = AQV_VLOAD(leaving_p + u * AQV_VEC);                                          \
        if (i > 0) {                                                                                        \
          sum[u] = sum[u] + AQV_VLOAD(entering_p + u * AQV_VEC);                                            \
          sum[u] = sum[u] - leaving;                                                                        \
        }                                                                                                   \
        const floatv ends = leaving + AQV_VLOAD(beyond_p + u * AQV_VEC);                                    \
        STORE((sum[u] + a * ends) * inv, u, i);                                                             \
      }                                                                                                     \
    }                                                                                                       \
    if (i < tail_begin) {                                                                                   \
      global const float* leaving_p = in + (size_t)(i - r - 1) * st;                                        \
      global const float* entering_p = in + (size_t)(i + r) * st;                                           \
      for (; i < tail_begin; ++i) {                                                                         \
        _Pragma("unroll") for (int u = 0; u < COUNT; ++u) {                                                 \
          const floatv leaving = AQV_VLOAD(leaving_p + u * AQV_VEC);                                        \
          const floatv entering = AQV_VLOAD(entering_p + u * AQV_VEC);                                      \
          const floatv beyond = AQV_VLOAD(entering_p + st + u * AQV_VEC);                                   \
          sum[u] = sum[u] + entering;                                                                       \
          sum[u] = sum[u] - leaving;                                                                        \
          const floatv ends = leaving + beyond;                                                             \
          STORE((sum[u] + a * ends) * inv, u, i);                                                           \
        }                                                                                                   \
        leaving_p += st;                                                                                    \
        entering_p += st;                                                                                   \
      }                                                                                                     \
    }                                                                                                       \
    for (; i < n; ++i) {                                                                                    \
      global const float* leaving_p = in + (size_t)aqv_reflect101((long)i - r - 1, n) * st;                 \
      global const float* entering_p = in + (size_t)aqv_reflect101((long)i + r, n) * st;                    \
      global const float* beyond_p = in + (size_t)aqv_reflect101((long)i + r + 1, n) * st;                  \
      _Pragma("unroll") for (int u = 0; u < COUNT; ++u) {                                                   \
        const floatv leaving = AQV_VLOAD(leaving_p + u * AQV_VEC);                                          \
        sum[u] = sum[u] + AQV_VLOAD(entering_p + u * AQV_VEC);                                              \
        sum[u] = sum[u] - leaving;                                                                          \
        const floatv ends = leaving + AQV_VLOAD(beyond_p + u * AQV_VEC);                                    \
        STORE((sum[u] + a * ends) * inv, u, i);                                                             \
      }                                                                                                     \
    }                                                                                                       \
  }

AQV_DEFINE_BOX_LINE(aqv_box_lines, AQV_UNROLL, AQV_STORE_ROW)
AQV_DEFINE_BOX_LINE(aqv_box_line, 1, AQV_STORE_ROW)
#if AQV_FUSED_TRANSPOSE
AQV_DEFINE_BOX_LINE(aqv_box_lines_transposed, AQV_UNROLL, AQV_STORE_TRANSPOSED)
AQV_DEFINE_BOX_LINE(aqv_box_line_transposed, 1, AQV_STORE_TRANSPOSED)
#endif

/* All AQV_PASSES passes along the columns of every plane (rows x stride floats, plane stride `plane`),
 * in one dispatch: one work-item per (AQV_UNROLL x AQV_VEC columns, plane), running the passes down its
 * own columns one after the other, so no barrier is needed. Pass 0 reads plane p / src_div of src (the
 * intensity planes are shared by the scales of a channel), passes 0 .. P-2 write ping[k % 2], the last
 * pass writes dst: transposed with row stride dst_stride when AQV_FUSED_TRANSPOSE (only the `cols` real
 * columns, each padded with 1.0f from `rows` to dst_stride), else in the layout of the source.
 * Constants per (pass k, scale s): radii[k * S + s], weights[2 (k * S + s)] = a, [+ 1] = 1 / W. */
kernel void box_passes(global const float* src, int src_div, global float* ping0, global float* ping1,
                       global float* dst, global const int* radii, global const float* weights, int groups,
                       int cols, int rows, int stride, int dst_stride, int plane, int planes) {
  const int g = (int)get_global_id(0), p = (int)get_global_id(1);
  if (g >= groups || p >= planes) return;
  const int s = p % AQV_SCALES;
  const int column = g * AQV_UNROLL * AQV_VEC;
  const int vectors = min(AQV_UNROLL, (stride - column) / AQV_VEC); /* stride is a multiple of AQV_VEC */
  const size_t base = (size_t)p * (size_t)plane;
  const size_t tstride = (size_t)dst_stride;
  const int valid = cols - column; /* real columns from `column` on (transposed stores only) */
  global const float* in = src + (size_t)(p / src_div) * (size_t)plane + (size_t)column;
  for (int k = 0; k < AQV_PASSES; ++k) {
    const int q = k * AQV_SCALES + s;
    const int r = radii[q];
    const float a = weights[2 * q], inv = weights[2 * q + 1];
    const int last = k + 1 == AQV_PASSES;
    global float* out = (last ? dst : ((k & 1) == 0 ? ping0 : ping1)) + base;
#if AQV_FUSED_TRANSPOSE
    if (last) {
      if (valid <= 0) return;
      out += (size_t)column * tstride;
      if (vectors == AQV_UNROLL) {
        aqv_box_lines_transposed(in, out, rows, stride, r, a, inv, tstride, valid);
      } else {
        for (int u = 0; u < vectors; ++u)
          aqv_box_line_transposed(in + u * AQV_VEC, out + (size_t)u * AQV_VEC * tstride, rows, stride, r, a, inv,
                                  tstride, valid - u * AQV_VEC);
      }
      for (int c = 0; c < min(valid, vectors * AQV_VEC); ++c)
        for (int i = rows; i < dst_stride; ++i) out[(size_t)c * tstride + (size_t)i] = 1.0f;
      return;
    }
#endif
    out += (size_t)column;
    if (vectors == AQV_UNROLL) {
      aqv_box_lines(in, out, rows, stride, r, a, inv, tstride, valid);
    } else {
      for (int u = 0; u < vectors; ++u)
        aqv_box_line(in + u * AQV_VEC, out + u * AQV_VEC, rows, stride, r, a, inv, tstride, valid);
    }
    in = out;
  }
}

/* ---------------------------------------------------------------------------------------------------- */
/* Transpose of every plane (GPU path): in_rows x in_cols (row stride in_stride) -> in_cols x in_rows   */
/* (row stride out_stride >= in_rows, padding columns 1.0f). Work-group AQV_TILE x AQV_TILE x 1.         */

kernel __attribute__((reqd_work_group_size(AQV_TILE, AQV_TILE, 1)))
void box_transpose(global const float* src, global float* dst, int in_cols, int in_rows, int in_stride,
                   int out_stride, int plane) {
  local float tile[AQV_TILE][AQV_TILE + 1];
  const int lx = (int)get_local_id(0), ly = (int)get_local_id(1);
  const int x0 = (int)get_group_id(1) * AQV_TILE; /* input columns = output rows */
  const int y0 = (int)get_group_id(0) * AQV_TILE; /* input rows = output columns */
  const size_t base = get_global_id(2) * (size_t)plane;
  {
    const int x = x0 + lx, y = y0 + ly;
    tile[ly][lx] = (x < in_cols && y < in_rows) ? src[base + (size_t)y * (size_t)in_stride + (size_t)x] : 1.0f;
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  {
    const int out_row = x0 + ly, out_col = y0 + lx;
    if (out_row < in_cols && out_col < out_stride)
      dst[base + (size_t)out_row * (size_t)out_stride + (size_t)out_col] = tile[lx][ly];
  }
}

/* ---------------------------------------------------------------------------------------------------- */
/* Combine: v = CRF * MSR (grey: v = MSR), the reference's loop per pixel and channel.                  */

/* reference::msrcr_log: frexp-style split, cell table, degree-4 log1p polynomial. */
inline floatv aqv_msrcr_log(floatv x, global const float* tables) {
  const uintv bits = AQV_AS_UINTV(x);
  const intv exponent = AQV_AS_INTV((bits >> 23) & 0xffu) - 127;
  const uintv cell = (bits >> (23 - AQV_LOG_TABLE_BITS)) & (uint)(AQV_LOG_TABLE_SIZE - 1);
  const floatv m = AQV_AS_FLOATV((bits & 0x007fffffu) | 0x3f800000u);
  const floatv centre =
      AQV_AS_FLOATV(0x3f800000u | (cell << (23 - AQV_LOG_TABLE_BITS)) | (uint)(1u << (22 - AQV_LOG_TABLE_BITS)));
  const floatv t = (m - centre) * aqv_gather(tables + AQV_TAB_INV_CELL, cell);
  floatv p = (floatv)(-0.25f);
  p = p * t + 0.333333343f;
  p = p * t - 0.5f;
  p = p * t + 1.0f;
  p = p * t;
  return AQV_CONVERT_FLOATV(exponent) * AQV_LN2 + (aqv_gather(tables + AQV_TAB_LN_CELL, cell) + p);
}

/* One work-item per (AQV_VEC pixels, row), all channels. Blurred planes and retinex planes have row
 * stride `stride` (padding lanes compute on 1.0f and store into the padding). */
kernel void msrcr_combine(global const uchar* input, global const float* blurred, global const float* tables,
                          global float* retinex, int width, int height, int stride, int plane, int rplane,
                          float inv_scales) {
  const int x0 = (int)get_global_id(0) * AQV_VEC, y = (int)get_global_id(1);
  if (x0 >= width || y >= height) return;
  global const uchar* row = input + (size_t)y * (size_t)width * AQV_IN_CHANNELS;
  const size_t i = (size_t)y * (size_t)stride + (size_t)x0;
  uintv level[AQV_CHANNELS];
  uintv sum_levels = (uintv)(0u);
  for (int c = 0; c < AQV_CHANNELS; ++c) {
    level[c] = aqv_levels(row, x0, width, c);
    sum_levels += level[c];
  }
  for (int c = 0; c < AQV_CHANNELS; ++c) {
    const floatv ln_l = aqv_gather(tables + AQV_TAB_LN_PIXEL, level[c]);
    floatv msr = (floatv)(0.0f);
    for (int s = 0; s < AQV_SCALES; ++s) {
      floatv b = AQV_VLOAD(blurred + (size_t)(c * AQV_SCALES + s) * (size_t)plane + i);
      b = select(b, (floatv)(1.0f), b < 1.0f); /* std::max(b, 1.0f) */
      msr = msr + (ln_l - aqv_msrcr_log(b, tables));
    }
    msr = msr * inv_scales;
#if AQV_CHANNELS == 3
    const floatv v =
        (aqv_gather(tables + AQV_TAB_LN_ALPHA_PIXEL, level[c]) - aqv_gather(tables + AQV_TAB_LN_SUM, sum_levels)) * msr;
#else
    const floatv v = msr;
#endif
    AQV_VSTORE(v, retinex + (size_t)c * (size_t)rplane + i);
  }
#if AQV_CHANNELS != 3
  (void)sum_levels;
#endif
}

/* ---------------------------------------------------------------------------------------------------- */
/* Colour balance: histogram of bins, bounds from the ranks, output levels.                               */

/* reference::balance_bin: floor(v * 1024 + 32768) clamped to [0, 65535], NaN -> 0. */
inline uintv aqv_balance_bin(floatv v) {
  const floatv scaled = floor(v * AQV_MSRCR_HIST_SCALE + AQV_MSRCR_HIST_OFFSET);
  const floatv clamped = fmin(select((floatv)(0.0f), scaled, scaled >= 0.0f), (floatv)(float)(AQV_MSRCR_HIST_BINS - 1));
  return AQV_CONVERT_UINTV(clamped);
}

#if AQV_HIST_PARTS == 0
/* GPUs: one work-item per (AQV_VEC pixels, row), global atomics into hist[c][bin]. */
kernel void msrcr_histogram(global const float* retinex, global uint* hist, int width, int height, int stride,
                            int rplane) {
  const int x0 = (int)get_global_id(0) * AQV_VEC, y = (int)get_global_id(1);
  if (x0 >= width || y >= height) return;
  const size_t i = (size_t)y * (size_t)stride + (size_t)x0;
  const int valid = min(AQV_VEC, width - x0);
  for (int c = 0; c < AQV_CHANNELS; ++c) {
    uint bins[AQV_VEC];
    AQV_VSTORE(aqv_balance_bin(AQV_VLOAD(retinex + (size_t)c * (size_t)rplane + i)), bins);
    global uint* h = hist + (size_t)c * AQV_MSRCR_HIST_BINS;
    for (int k = 0; k < valid; ++k) atomic_inc(h + bins[k]);
  }
}
#else
/* CPUs: work-item (part, c) counts rows [part h / P, (part + 1) h / P) of channel c into its own partial
 * histogram hist[part][c][bin], without atomics; run with one work-item per work-group. */
kernel void msrcr_histogram(global const float* retinex, global uint* hist, int width, int height, int stride,
                            int rplane) {
  const int part = (int)get_global_id(0), c = (int)get_global_id(1);
  if (part >= AQV_HIST_PARTS || c >= AQV_CHANNELS) return;
  const int y0 = (int)(((long)height * part) / AQV_HIST_PARTS);
  const int y1 = (int)(((long)height * (part + 1)) / AQV_HIST_PARTS);
  global uint* h = hist + ((size_t)part * AQV_CHANNELS + (size_t)c) * AQV_MSRCR_HIST_BINS;
  global const float* plane = retinex + (size_t)c * (size_t)rplane;
  for (int y = y0; y < y1; ++y) {
    global const float* row = plane + (size_t)y * (size_t)stride;
    for (int x0 = 0; x0 < width; x0 += AQV_VEC) {
      uint bins[AQV_VEC];
      AQV_VSTORE(aqv_balance_bin(AQV_VLOAD(row + x0)), bins);
      const int valid = min(AQV_VEC, width - x0);
      for (int k = 0; k < valid; ++k) h[bins[k]] += 1u;
    }
  }
}
#endif

/* One work-group per channel: lo = the smallest bin whose inclusive cumulative count exceeds rank_lo,
 * hi likewise for rank_hi (reference::balance_bounds), summing the partial histograms. Each work-item
 * sums a contiguous chunk of bins, a work-group prefix sum places the chunks, and the work-item whose
 * chunk holds a rank scans it. Also writes, for msrcr_output, the exact division by 2 (hi + 1 - lo) as a
 * multiply-high: balance[c] = (m, shift) with floor(N / D) = mul_hi(N, m) >> shift for all N < 2^25. */
#define AQV_BOUNDS_CHUNK (AQV_MSRCR_HIST_BINS / AQV_BOUNDS_WG)
inline uint aqv_bin_count(global const uint* h, int bin) {
  uint count = 0;
  for (int part = 0; part < AQV_HIST_COPIES; ++part)
    count += h[(size_t)part * AQV_CHANNELS * AQV_MSRCR_HIST_BINS + (size_t)bin];
  return count;
}
kernel __attribute__((reqd_work_group_size(AQV_BOUNDS_WG, 1, 1)))
void msrcr_bounds(global const uint* hist, global uint* bounds, global uint* balance, uint rank_lo, uint rank_hi) {
  local uint prefix[AQV_BOUNDS_WG];
  local uint found[2];
  const int lid = (int)get_local_id(0);
  const int c = (int)get_group_id(0);
  global const uint* h = hist + (size_t)c * AQV_MSRCR_HIST_BINS;
  const int first = lid * AQV_BOUNDS_CHUNK;
  uint total = 0;
  for (int j = 0; j < AQV_BOUNDS_CHUNK; ++j) total += aqv_bin_count(h, first + j);
  prefix[lid] = total;
  barrier(CLK_LOCAL_MEM_FENCE);
  for (int offset = 1; offset < AQV_BOUNDS_WG; offset <<= 1) {
    const uint add = lid >= offset ? prefix[lid - offset] : 0u;
    barrier(CLK_LOCAL_MEM_FENCE);
    prefix[lid] += add;
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  const uint inclusive = prefix[lid];
  const uint exclusive = inclusive - total; /* counts never exceed 2^31 pixels: no overflow */
  if (exclusive <= rank_lo && rank_lo < inclusive) {
    uint cumulative = exclusive;
    for (int j = 0; j < AQV_BOUNDS_CHUNK; ++j) {
      cumulative += aqv_bin_count(h, first + j);
      if (cumulative > rank_lo) { found[0] = (uint)(first + j); break; }
    }
  }
  if (exclusive <= rank_hi && rank_hi < inclusive) {
    uint cumulative = exclusive;
    for (int j = 0; j < AQV_BOUNDS_CHUNK; ++j) {
      cumulative += aqv_bin_count(h, first + j);
      if (cumulative > rank_hi) { found[1] = (uint)(first + j); break; }
    }
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  if (lid == 0) {
    const uint lo = found[0], hi = found[1];
    bounds[2 * c] = lo;
    bounds[2 * c + 1] = hi;
    /* N = (2 (q - lo) + 1) 255 + den < 256 D <= 2^25 with D = 2 den <= 2^17. With l = ceil(log2 D) and
     * k = max(32, 25 + l), m = ceil(2^k / D) < 2^32 satisfies m D - 2^k < D <= 2^l, so N (m D - 2^k) < 2^k
     * and floor(N m / 2^k) = floor(N / D) (Granlund-Montgomery). */
    const uint d = 2u * (hi + 1u - lo);
    uint l = 0;
    while ((1u << l) < d) ++l;
    const uint k = max(32u, 25u + l);
    const ulong m = ((1ul << k) + (ulong)d - 1ul) / (ulong)d;
    balance[2 * c] = (uint)m;
    balance[2 * c + 1] = k - 32u;
  }
}

/* One work-item per (AQV_VEC pixels, row), all channels, interleaved output bytes. */
kernel void msrcr_output(global const float* retinex, global const uint* bounds, global const uint* balance,
                         global uchar* output, int width, int height, int stride, int rplane, float gain,
                         float offset) {
  const int x0 = (int)get_global_id(0) * AQV_VEC, y = (int)get_global_id(1);
  if (x0 >= width || y >= height) return;
  const size_t i = (size_t)y * (size_t)stride + (size_t)x0;
  uchar bytes[AQV_VEC * AQV_CHANNELS];
  for (int c = 0; c < AQV_CHANNELS; ++c) {
    const floatv v = AQV_VLOAD(retinex + (size_t)c * (size_t)rplane + i);
#if AQV_OUTPUT_MODE == AQV_MSRCR_OUTPUT_BALANCE
    (void)gain;
    (void)offset;
    /* reference::balance_level in the same unsigned integers, the division by 2 den as a multiply-high. */
    const uint lo = bounds[2 * c], hi = bounds[2 * c + 1];
    const uint den = hi + 1u - lo;
    const uintv q = min(max(aqv_balance_bin(v), (uintv)(lo)), (uintv)(hi));
    const uintv n = (2u * (q - lo) + 1u) * 255u + den;
    const uintv level = min(mul_hi(n, (uintv)(balance[2 * c])) >> balance[2 * c + 1], (uintv)(255u));
#else
    (void)bounds;
    (void)balance;
    /* reference::gain_offset_level: rint rounds half to even like std::nearbyint in the default mode. */
    const floatv g = rint(gain * v + offset);
    const uintv level = AQV_CONVERT_UINTV(fmin(fmax(g, (floatv)(0.0f)), (floatv)(255.0f)));
#endif
    uint lanes[AQV_VEC];
    AQV_VSTORE(level, lanes);
    for (int k = 0; k < AQV_VEC; ++k) bytes[k * AQV_CHANNELS + c] = (uchar)lanes[k];
  }
  global uchar* out = output + ((size_t)y * (size_t)width + (size_t)x0) * AQV_CHANNELS;
  const int valid = min(AQV_VEC, width - x0) * AQV_CHANNELS;
  if (valid == AQV_VEC * AQV_CHANNELS) {
    for (int k = 0; k < AQV_VEC * AQV_CHANNELS; ++k) out[k] = bytes[k];
  } else {
    for (int k = 0; k < valid; ++k) out[k] = bytes[k];
  }
}
