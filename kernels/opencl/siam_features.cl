/* The Siamese tracker's hand-made crop features on OpenCL C 1.2: reference::siam::crop_features
 * (reference/siam_features.cpp), its integer pipeline step for step -- fixed-point bilinear samples with
 * the fill colour outside the frame, grey, central-difference gradients (one sample of border around
 * the crop), L1 magnitude, the orientation bin by the integer sign test, integer sums per cell -- then
 * the reference's float divisions. Built by host/src/opencl/cl_siam_features.cpp with -cl-std=CL1.2 and
 *   AQV_SIAM_FRAME_CHANNELS  1 (grey) or 3 (B,G,R) bytes per frame pixel
 * Frames are tightly packed 8-bit rows; crops[n] = (x0, y0, step_x, step_y) in 1/256 px; the output is
 * [crop][AQV_SIAM_CHANNELS][cells][cells] floats.
 *   siam_cells     CPU devices: one work-item per (cell x, cell y, crop), the cell's 8 columns as the
 *                  lanes of int8 vectors, a row of samples at a time, plus the one-sample border its
 *                  gradients need; per-bin sums as masked vector adds.
 *   siam_cells_wg  GPUs: an 8 x 8 work-group per cell, one sample per work-item; grey staged in local
 *                  memory for the gradients and the sums taken with local integer atomics (exact in any
 *                  order). */
#pragma OPENCL FP_CONTRACT OFF

#include "siam_constants.h"

#ifndef AQV_SIAM_FRAME_CHANNELS
#define AQV_SIAM_FRAME_CHANNELS 1
#endif
#if AQV_SIAM_FRAME_CHANNELS != 1 && AQV_SIAM_FRAME_CHANNELS != 3
#error "AQV_SIAM_FRAME_CHANNELS must be 1 or 3"
#endif
#if AQV_SIAM_CELL != 8
#error "the siam kernels assume 8 x 8 cells"
#endif

#define ONE (1 << AQV_SIAM_FRAC_BITS)
#define SIDE (AQV_SIAM_CELL + 2) /* a cell's samples with their gradient border */
#define CELL_LEVELS ((float)(AQV_SIAM_CELL * AQV_SIAM_CELL) * 255.0f)

/* floor(v / 256) and v mod 256 of a fixed-point coordinate, for negative v too (no reliance on >> of
 * negative ints): v - (v & 255) is an exact multiple of 256. */
inline int fixed_floor(int v) { return (v - (v & (ONE - 1))) / ONE; }
inline int fixed_frac(int v) { return v & (ONE - 1); }

typedef struct {
  int v[AQV_SIAM_FRAME_CHANNELS];
} Sample;

/* Sample (i, j) of a crop: the rounded-half-up bilinear blend of each channel, neighbours outside the
 * frame taking the fill colour. Addresses are clamped into the frame and the fill chosen by select, so
 * that no read leaves the frame and there is no branch per channel. */
inline Sample sample_at(global const uchar* frame, int width, int height, int4 crop, int i, int j, const int* fill) {
  const int py = crop.y + i * crop.w, px = crop.x + j * crop.z;
  const int y = fixed_floor(py), fy = fixed_frac(py), x = fixed_floor(px), fx = fixed_frac(px);
  const int in_y0 = y >= 0 && y < height, in_y1 = y + 1 >= 0 && y + 1 < height;
  const int in_x0 = x >= 0 && x < width, in_x1 = x + 1 >= 0 && x + 1 < width;
  global const uchar* row0 = frame + (size_t)clamp(y, 0, height - 1) * (size_t)width * AQV_SIAM_FRAME_CHANNELS;
  global const uchar* row1 = frame + (size_t)clamp(y + 1, 0, height - 1) * (size_t)width * AQV_SIAM_FRAME_CHANNELS;
  const int col0 = clamp(x, 0, width - 1) * AQV_SIAM_FRAME_CHANNELS, col1 = clamp(x + 1, 0, width - 1) * AQV_SIAM_FRAME_CHANNELS;
  Sample s;
  _Pragma("unroll") for (int c = 0; c < AQV_SIAM_FRAME_CHANNELS; ++c) {
    const int p00 = in_y0 && in_x0 ? (int)row0[col0 + c] : fill[c], p01 = in_y0 && in_x1 ? (int)row0[col1 + c] : fill[c];
    const int p10 = in_y1 && in_x0 ? (int)row1[col0 + c] : fill[c], p11 = in_y1 && in_x1 ? (int)row1[col1 + c] : fill[c];
    const int top = p00 * (ONE - fx) + p01 * fx, bottom = p10 * (ONE - fx) + p11 * fx;
    s.v[c] = (top * (ONE - fy) + bottom * fy + (1 << 15)) >> 16; /* >= 0: the shift is a floor */
  }
  return s;
}

inline int grey_of(Sample s) {
#if AQV_SIAM_FRAME_CHANNELS == 1
  return s.v[0];
#else
  return (29 * s.v[0] + 150 * s.v[1] + 77 * s.v[2] + 128) >> 8;
#endif
}

/* The orientation bin of (dx, dy): folded into [0, 180) degrees, then boundaries k * 20 degrees passed. */
constant int bin_cos[8] = {AQV_SIAM_BIN_COS};
constant int bin_sin[8] = {AQV_SIAM_BIN_SIN};

inline int orientation_bin(int dx, int dy) {
  if (dy < 0 || (dy == 0 && dx < 0)) {
    dx = -dx;
    dy = -dy;
  }
  int bin = 0;
  _Pragma("unroll") for (int k = 0; k < 8; ++k) bin += bin_cos[k] * dy - bin_sin[k] * dx > 0 ? 1 : 0;
  return bin;
}

/* The cell's 12 values from its integer sums, as the reference divides them. */
inline void write_cell(global float* maps, uint plane, uint cell, const int* bins, int grey, int red_green, int yellow_blue) {
  int total = 0;
  for (int b = 0; b < AQV_SIAM_ORIENTATIONS; ++b) total += bins[b];
  const float norm = (float)total + AQV_SIAM_GRADIENT_EPS;
  for (int b = 0; b < AQV_SIAM_ORIENTATIONS; ++b) maps[(size_t)b * plane + cell] = (float)bins[b] / norm;
  maps[(size_t)AQV_SIAM_GREY_CHANNEL * plane + cell] = (float)grey / CELL_LEVELS;
  maps[(size_t)AQV_SIAM_RG_CHANNEL * plane + cell] = (float)red_green / CELL_LEVELS;
  maps[(size_t)AQV_SIAM_YB_CHANNEL * plane + cell] = (float)yellow_blue / (2.0f * CELL_LEVELS);
}

#define AQV_SIAM_PARAMS                                                                                       \
  global const uchar *frame, int width, int height, global const int4 *crops, uint count, int fill_b, int fill_g, \
      int fill_r, uint cells, global float *out

/* siam_cells: a cell's 8 columns as the lanes of int8 vectors (a row of samples at a time), its two
 * border columns as scalars. */

/* Interior columns j0 + 1 .. j0 + 8 of a cell: each sample's left and right frame neighbours (byte
 * offsets in a row, clamped into the frame), x fraction and whether each neighbour is inside (-1) or
 * takes the fill (0). */
typedef struct {
  int8 col0, col1, fx, in0, in1;
} Columns;

inline Columns interior_columns(int4 crop, int j0, int width) {
  const int8 px = (int8)(crop.x) + ((int8)(j0 + 1) + (int8)(0, 1, 2, 3, 4, 5, 6, 7)) * (int8)(crop.z);
  const int8 x = (px - (px & (int8)(ONE - 1))) / (int8)(ONE); /* floor, as fixed_floor */
  Columns c;
  c.fx = px & (int8)(ONE - 1);
  c.in0 = (x >= (int8)(0)) & (x < (int8)(width));
  c.in1 = (x + (int8)(1) >= (int8)(0)) & (x + (int8)(1) < (int8)(width));
  c.col0 = clamp(x, (int8)(0), (int8)(width - 1)) * (int8)(AQV_SIAM_FRAME_CHANNELS);
  c.col1 = clamp(x + (int8)(1), (int8)(0), (int8)(width - 1)) * (int8)(AQV_SIAM_FRAME_CHANNELS);
  return c;
}

inline int8 gather8(global const uchar* row, int8 at) {
  return (int8)(row[at.s0], row[at.s1], row[at.s2], row[at.s3], row[at.s4], row[at.s5], row[at.s6], row[at.s7]);
}

/* The 8 interior samples of sample row i, per channel (the same blend as sample_at). */
inline void interior_row(global const uchar* frame, int width, int height, int4 crop, int i, Columns cols, const int* fill,
                         int8* v) {
  const int py = crop.y + i * crop.w;
  const int y = fixed_floor(py), fy = fixed_frac(py);
  const int8 in_y0 = (int8)(y >= 0 && y < height ? -1 : 0), in_y1 = (int8)(y + 1 >= 0 && y + 1 < height ? -1 : 0);
  global const uchar* row0 = frame + (size_t)clamp(y, 0, height - 1) * (size_t)width * AQV_SIAM_FRAME_CHANNELS;
  global const uchar* row1 = frame + (size_t)clamp(y + 1, 0, height - 1) * (size_t)width * AQV_SIAM_FRAME_CHANNELS;
  const int8 wx = (int8)(ONE) - cols.fx;
  _Pragma("unroll") for (int c = 0; c < AQV_SIAM_FRAME_CHANNELS; ++c) {
    const int8 f = (int8)(fill[c]);
    const int8 p00 = select(f, gather8(row0 + c, cols.col0), in_y0 & cols.in0);
    const int8 p01 = select(f, gather8(row0 + c, cols.col1), in_y0 & cols.in1);
    const int8 p10 = select(f, gather8(row1 + c, cols.col0), in_y1 & cols.in0);
    const int8 p11 = select(f, gather8(row1 + c, cols.col1), in_y1 & cols.in1);
    const int8 top = p00 * wx + p01 * cols.fx, bottom = p10 * wx + p11 * cols.fx;
    v[c] = (top * (int8)(ONE - fy) + bottom * (int8)(fy) + (int8)(1 << 15)) >> 16; /* >= 0: a floor */
  }
}

inline int8 grey8(const int8* v) {
#if AQV_SIAM_FRAME_CHANNELS == 1
  return v[0];
#else
  return ((int8)(29) * v[0] + (int8)(150) * v[1] + (int8)(77) * v[2] + (int8)(128)) >> 8;
#endif
}

inline int sum8(int8 v) {
  const int4 h = v.lo + v.hi;
  return h.s0 + h.s1 + h.s2 + h.s3;
}

/* Work-item (cx, cy, n): cell (cx, cy) of crop n. */
kernel void siam_cells(AQV_SIAM_PARAMS) {
  const uint cx = (uint)get_global_id(0), cy = (uint)get_global_id(1), n = (uint)get_global_id(2);
  if (cx >= cells || cy >= cells || n >= count) return;
  const int fill[3] = {fill_b, fill_g, fill_r};
  const int4 crop = crops[n];
  const int i0 = (int)cy * AQV_SIAM_CELL - 1, j0 = (int)cx * AQV_SIAM_CELL - 1;
  const Columns cols = interior_columns(crop, j0, width);
  /* Grey of sample rows 0..9 (the cell's rows and the rows above and below): the 8 interior columns,
   * and for rows 1..8 the left and right border columns (the corners are never read). */
  int8 grey[SIDE];
  int left[SIDE], right[SIDE];
  int8 grey_sum = (int8)(0), red_green = (int8)(0), yellow_blue = (int8)(0);
  for (int a = 0; a < SIDE; ++a) {
    int8 v[AQV_SIAM_FRAME_CHANNELS];
    interior_row(frame, width, height, crop, i0 + a, cols, fill, v);
    grey[a] = grey8(v);
    if (a == 0 || a == SIDE - 1) continue;
    grey_sum += grey[a];
#if AQV_SIAM_FRAME_CHANNELS == 3
    red_green += v[2] - v[1];
    yellow_blue += v[2] + v[1] - (int8)(2) * v[0];
#endif
    left[a] = grey_of(sample_at(frame, width, height, crop, i0 + a, j0, fill));
    right[a] = grey_of(sample_at(frame, width, height, crop, i0 + a, j0 + SIDE - 1, fill));
  }
  /* Gradients of the cell's rows; per bin, the magnitudes of the lanes in that bin. */
  int8 bins[AQV_SIAM_ORIENTATIONS];
  for (int b = 0; b < AQV_SIAM_ORIENTATIONS; ++b) bins[b] = (int8)(0);
  for (int a = 1; a < SIDE - 1; ++a) {
    const int8 west = shuffle2((int8)(left[a]), grey[a], (uint8)(0, 8, 9, 10, 11, 12, 13, 14));
    const int8 east = shuffle2(grey[a], (int8)(right[a]), (uint8)(1, 2, 3, 4, 5, 6, 7, 8));
    const int8 dx = east - west, dy = grey[a + 1] - grey[a - 1];
    const int8 magnitude = convert_int8(abs(dx) + abs(dy));
    /* orientation_bin, lane-wise: fold into [0, 180), count the boundaries passed (a true compare is -1). */
    const int8 flip = (dy < (int8)(0)) | ((dy == (int8)(0)) & (dx < (int8)(0)));
    const int8 fdx = select(dx, -dx, flip), fdy = select(dy, -dy, flip);
    int8 bin = (int8)(0);
    _Pragma("unroll") for (int k = 0; k < 8; ++k) bin -= (int8)(bin_cos[k]) * fdy - (int8)(bin_sin[k]) * fdx > (int8)(0);
    _Pragma("unroll") for (int b = 0; b < AQV_SIAM_ORIENTATIONS; ++b) bins[b] += select((int8)(0), magnitude, bin == (int8)(b));
  }
  int sums[AQV_SIAM_ORIENTATIONS];
  for (int b = 0; b < AQV_SIAM_ORIENTATIONS; ++b) sums[b] = sum8(bins[b]);
  write_cell(out + (size_t)n * AQV_SIAM_CHANNELS * cells * cells, cells * cells, cy * cells + cx, sums, sum8(grey_sum),
             sum8(red_green), sum8(yellow_blue));
}

/* Work-group (cx, cy, n) of AQV_SIAM_CELL x AQV_SIAM_CELL work-items: cell (cx, cy) of crop n. */
kernel void siam_cells_wg(AQV_SIAM_PARAMS) {
  local int grey[SIDE * SIDE];
  local int sums[AQV_SIAM_CHANNELS]; /* the bins, then grey, red-green, yellow-blue */
  const uint cx = (uint)get_group_id(0), cy = (uint)get_group_id(1), n = (uint)get_group_id(2);
  const uint lid = (uint)(get_local_id(1) * get_local_size(0) + get_local_id(0));
  const uint group = (uint)(get_local_size(0) * get_local_size(1));
  if (cx >= cells || cy >= cells || n >= count) return; /* uniform in the work-group */
  const int fill[3] = {fill_b, fill_g, fill_r};
  const int4 crop = crops[n];
  const int i0 = (int)cy * AQV_SIAM_CELL - 1, j0 = (int)cx * AQV_SIAM_CELL - 1;
  for (uint e = lid; e < AQV_SIAM_CHANNELS; e += group) sums[e] = 0;
  barrier(CLK_LOCAL_MEM_FENCE);
  for (uint e = lid; e < SIDE * SIDE; e += group) {
    const int a = (int)(e / SIDE), b = (int)(e % SIDE);
    const int border_row = a == 0 || a == SIDE - 1, border_col = b == 0 || b == SIDE - 1;
    if (border_row && border_col) continue;
    const Sample s = sample_at(frame, width, height, crop, i0 + a, j0 + b, fill);
    grey[e] = grey_of(s);
    if (border_row || border_col) continue;
    atomic_add(&sums[AQV_SIAM_GREY_CHANNEL], grey[e]);
#if AQV_SIAM_FRAME_CHANNELS == 3
    atomic_add(&sums[AQV_SIAM_RG_CHANNEL], s.v[2] - s.v[1]);
    atomic_add(&sums[AQV_SIAM_YB_CHANNEL], s.v[2] + s.v[1] - 2 * s.v[0]);
#endif
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  for (uint e = lid; e < AQV_SIAM_CELL * AQV_SIAM_CELL; e += group) {
    const int a = (int)(e / AQV_SIAM_CELL) + 1, b = (int)(e % AQV_SIAM_CELL) + 1;
    const int dx = grey[a * SIDE + b + 1] - grey[a * SIDE + b - 1], dy = grey[(a + 1) * SIDE + b] - grey[(a - 1) * SIDE + b];
    atomic_add(&sums[orientation_bin(dx, dy)], (int)(abs(dx) + abs(dy)));
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  if (lid == 0) {
    int bins[AQV_SIAM_ORIENTATIONS];
    for (int b = 0; b < AQV_SIAM_ORIENTATIONS; ++b) bins[b] = sums[b];
    write_cell(out + (size_t)n * AQV_SIAM_CHANNELS * cells * cells, cells * cells, cy * cells + cx, bins,
               sums[AQV_SIAM_GREY_CHANNEL], sums[AQV_SIAM_RG_CHANNEL], sums[AQV_SIAM_YB_CHANNEL]);
  }
}
