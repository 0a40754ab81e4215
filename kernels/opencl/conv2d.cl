/* Grouped 2-D convolution with bias, activation and an optional residual on OpenCL C 1.2:
 * reference::conv2d (reference/conv2d.cpp). Built by host/src/opencl/cl_conv2d.cpp with -cl-std=CL1.2 and:
 *   AQV_VEC        lanes of a vector: consecutive outputs along x (1 on GPUs: one output per work-item)
 *   AQV_UNROLL     vectors per work-item in conv2d_pointwise (independent sums along the plane)
 *   AQV_OUTS       output channels per work-item (of one group): each input load feeds AQV_OUTS sums
 *   AQV_ROWS       output rows per work-item in conv2d_rows (they share input rows)
 *   AQV_K, AQV_S, AQV_P  kernel side, stride, padding: fixed loop bounds and load shapes
 *   AQV_ACT        the activation (AQV_ACT_*), AQV_RESIDUAL 0 or 1
 * Tensors are [count][channels][h][w] floats, weights [out][in / groups][k][k]. Every output sums its
 * taps in the reference's order (input channel, kernel row, kernel column) from 0, padding taps as
 * products with 0, through mad() (fused where the device has FMA: exact on integer data, within the
 * tolerance otherwise); the activation is evaluated term for term like reference::activate, with
 * contraction off. */
#pragma OPENCL FP_CONTRACT OFF
#include "nn_constants.h"

#ifndef AQV_VEC
#define AQV_VEC 1
#endif
#ifndef AQV_UNROLL
#define AQV_UNROLL 1
#endif
#ifndef AQV_OUTS
#define AQV_OUTS 1
#endif
#ifndef AQV_K
#define AQV_K 1
#endif
#ifndef AQV_S
#define AQV_S 1
#endif
#ifndef AQV_P
#define AQV_P 0
#endif
#ifndef AQV_ACT
#define AQV_ACT AQV_ACT_NONE
#endif
#ifndef AQV_RESIDUAL
#define AQV_RESIDUAL 0
#endif

#define AQV_CAT_(a, b) a##b
#define AQV_CAT(a, b) AQV_CAT_(a, b)
#if AQV_VEC == 2 || AQV_VEC == 4 || AQV_VEC == 8 || AQV_VEC == 16
typedef AQV_CAT(float, AQV_VEC) floatv;
#define AQV_VLOAD(p) AQV_CAT(vload, AQV_VEC)(0, (p))
#define AQV_VSTORE(v, p) AQV_CAT(vstore, AQV_VEC)((v), 0, (p))
#elif AQV_VEC == 1
typedef float floatv;
#define AQV_VLOAD(p) (*(p))
#define AQV_VSTORE(v, p) (*(p) = (v))
#else
#error "AQV_VEC must be 1, 2, 4, 8 or 16"
#endif

/* reference::activate, term for term (std::max(x, 0) is x < 0 ? 0 : x, std::min(m, 6) is 6 < m ? 6 : m,
 * std::clamp(t, 0, 1) is t < 0 ? 0 : 1 < t ? 1 : t). select() works on scalars and vectors alike. */
inline floatv aqv_activate(floatv x) {
  const floatv zero = (floatv)(0.0f);
#if AQV_ACT == AQV_ACT_NONE
  return x;
#elif AQV_ACT == AQV_ACT_RELU
  return select(x, zero, x < zero);
#elif AQV_ACT == AQV_ACT_RELU6
  const floatv m = select(x, zero, x < zero), six = (floatv)(6.0f);
  return select(m, six, six < m);
#elif AQV_ACT == AQV_ACT_HARD_SWISH || AQV_ACT == AQV_ACT_HARD_SIGMOID
  const floatv one = (floatv)(1.0f);
  const floatv t = x * (floatv)(AQV_ACT_HARD_SLOPE) + (floatv)(0.5f);
  const floatv c = select(select(t, one, one < t), zero, t < zero);
#if AQV_ACT == AQV_ACT_HARD_SWISH
  return x * c;
#else
  return c;
#endif
#elif AQV_ACT == AQV_ACT_SIGMOID
  return (floatv)(1.0f) / ((floatv)(1.0f) + exp(-x));
#elif AQV_ACT == AQV_ACT_EXP
  return exp(x);
#else
#error "unknown AQV_ACT"
#endif
}

/* Work-item (b, g) of both kernels: output channels o0 .. o0 + AQV_OUTS - 1 of map n, within one group;
 * g = n * groups * out_blocks + group * out_blocks + ob (out_blocks = ceil(per_group_out / AQV_OUTS)).
 * Channels past the group's end repeat its last channel and are not stored. */
#define AQV_OUT_CHANNELS                                                                            \
  const uint per_map = groups * out_blocks;                                                         \
  const uint n = g / per_map, group = (g % per_map) / out_blocks, ob = g % out_blocks;              \
  const uint first_out = group * per_group_out + ob * AQV_OUTS;                                     \
  const uint outs = min((uint)AQV_OUTS, per_group_out - ob * AQV_OUTS);                             \
  global const float* wo[AQV_OUTS];                                                                 \
  float bo[AQV_OUTS];                                                                               \
  _Pragma("unroll") for (int m = 0; m < AQV_OUTS; ++m) {                                            \
    const uint o = first_out + min((uint)m, outs - 1u);                                             \
    wo[m] = weights + (size_t)o * per_group_in * (AQV_K * AQV_K);                                   \
    bo[m] = bias[o];                                                                                \
  }                                                                                                 \
  global const float* src = input + ((size_t)n * in_channels + (size_t)group * per_group_in) * in_plane;

/* 1x1, stride 1, no padding: a matrix product per map, out[o][q] = sum_c w[o][c] in[c][q] over the flat
 * plane q. A work-item takes AQV_UNROLL vectors of consecutive q for AQV_OUTS channels; each input vector
 * feeds AQV_OUTS sums. The last block of a plane reads on into the next plane (or, for the last plane,
 * into the tensor's zeroed slack: AQV_VEC x AQV_UNROLL <= 64 floats) and stores only the plane's part.
 * b: block of AQV_VEC x AQV_UNROLL positions (blocks per plane = ceil(plane / block)). */
kernel void conv2d_pointwise(global const float* input, global const float* weights, global const float* bias,
                             global const float* residual, global float* out, uint in_channels, uint out_channels,
                             uint groups, uint per_group_in, uint per_group_out, uint out_blocks, uint plane,
                             uint blocks, uint items) {
  const uint b = (uint)get_global_id(0), g = (uint)get_global_id(1);
  if (b >= blocks || g >= items) return;
  const size_t in_plane = plane;
  AQV_OUT_CHANNELS
  const uint q0 = b * (AQV_VEC * AQV_UNROLL);
  src += q0;
  floatv acc[AQV_OUTS][AQV_UNROLL];
  _Pragma("unroll") for (int m = 0; m < AQV_OUTS; ++m)
    _Pragma("unroll") for (int u = 0; u < AQV_UNROLL; ++u) acc[m][u] = (floatv)(0.0f);
  for (uint c = 0; c < per_group_in; ++c, src += in_plane) {
    floatv v[AQV_UNROLL];
    _Pragma("unroll") for (int u = 0; u < AQV_UNROLL; ++u) v[u] = AQV_VLOAD(src + u * AQV_VEC);
    _Pragma("unroll") for (int m = 0; m < AQV_OUTS; ++m) {
      const floatv w = (floatv)(wo[m][c]);
      _Pragma("unroll") for (int u = 0; u < AQV_UNROLL; ++u) acc[m][u] = mad(w, v[u], acc[m][u]);
    }
  }
  const uint full = min((uint)(AQV_VEC * AQV_UNROLL), plane - q0);
  _Pragma("unroll") for (int m = 0; m < AQV_OUTS; ++m) {
    if ((uint)m >= outs) continue;
    const size_t at = ((size_t)n * out_channels + first_out + (uint)m) * plane + q0;
    _Pragma("unroll") for (int u = 0; u < AQV_UNROLL; ++u) {
      floatv r = aqv_activate(acc[m][u] + (floatv)(bo[m]));
      const uint l0 = (uint)u * AQV_VEC;
      if (l0 + AQV_VEC <= full) {
#if AQV_RESIDUAL
        r += AQV_VLOAD(residual + at + l0);
#endif
        AQV_VSTORE(r, out + at + l0);
      } else if (l0 < full) {
        float lanes[AQV_VEC];
        AQV_VSTORE(r, lanes);
        for (uint l = l0; l < full; ++l) {
#if AQV_RESIDUAL
          out[at + l] = lanes[l - l0] + residual[at + l];
#else
          out[at + l] = lanes[l - l0];
#endif
        }
      }
    }
  }
}

/* Any kernel, stride and padding: a work-item takes AQV_VEC consecutive outputs x0 .. x0 + AQV_VEC - 1 of
 * AQV_ROWS output rows y0 .. for AQV_OUTS channels. Per input channel it walks the input rows the output
 * rows share (t < span = (ROWS - 1) x S + K) and per tap column j loads the lanes' inputs x * S + j - P
 * once, feeding every output row r whose kernel row i = t - r x S is in 0..K-1, so that an output still
 * sums in the order channel, kernel row, kernel column. Two paths, chosen per work-item:
 * - interior (every lane of every tap column inside the row): fully unrolled, each tap one vector load
 *   (stride 2: the even lanes of two, reading at most one float past the row, inside the next row or the
 *   tensor's slack);
 * - border (padding columns, a row's last block, maps narrower than the lanes): rolled loops that stage
 *   the input row's span of (VEC - 1) x S + K floats, zeros outside the row, in private memory and take
 *   the taps from there. Rolled, so that PoCL builds the program in seconds: fully unrolled border code
 *   took 16-20 s to build for the 3x3 and 5x5 stride-2 depthwise layers.
 * Rows past oh are computed from the rows that exist and not stored.
 * Work-item (b, yb, g): x0 = b x AQV_VEC (x_blocks = ceil(ow / AQV_VEC)), y0 = yb x AQV_ROWS. */
#ifndef AQV_ROWS
#define AQV_ROWS 1
#endif
#define AQV_SPAN ((AQV_ROWS - 1) * AQV_S + AQV_K)
#define AQV_REACH ((AQV_VEC - 1) * AQV_S + AQV_K)

/* The lanes' inputs x * S + j - P of tap column j from `p` = the first lane's input, in SPACE memory. */
#if AQV_S == 1 || AQV_VEC == 1
#define AQV_TAP(p, SPACE) AQV_VLOAD(p)
#elif AQV_S == 2 && AQV_VEC == 16
#define AQV_TAP(p, SPACE) ((float16)(vload16(0, (p)).even, vload16(1, (p)).even))
#elif AQV_S == 2 && AQV_VEC == 8
#define AQV_TAP(p, SPACE) (vload16(0, (p)).even)
#elif AQV_S == 2 && AQV_VEC == 4
#define AQV_TAP(p, SPACE) (vload8(0, (p)).even)
#elif AQV_S == 2 && AQV_VEC == 2
#define AQV_TAP(p, SPACE) (vload4(0, (p)).even)
#else
#define AQV_TAP(p, SPACE) aqv_gather_##SPACE(p)
#endif
#define AQV_DEFINE_GATHER(SPACE)                                         \
  inline floatv aqv_gather_##SPACE(SPACE const float* p) {               \
    float lanes[AQV_VEC];                                                \
    for (int l = 0; l < AQV_VEC; ++l) lanes[l] = p[l * AQV_S];           \
    return AQV_VLOAD(lanes);                                             \
  }
AQV_DEFINE_GATHER(global)
AQV_DEFINE_GATHER(private)

kernel void conv2d_rows(global const float* input, global const float* weights, global const float* bias,
                        global const float* residual, global float* out, uint in_channels, uint out_channels,
                        uint groups, uint per_group_in, uint per_group_out, uint out_blocks, uint ih, uint iw,
                        uint oh, uint ow, uint x_blocks, uint y_blocks, uint items) {
  const uint b = (uint)get_global_id(0), yb = (uint)get_global_id(1), g = (uint)get_global_id(2);
  if (b >= x_blocks || yb >= y_blocks || g >= items) return;
  const size_t in_plane = (size_t)ih * iw;
  AQV_OUT_CHANNELS
  const int x0 = (int)(b * AQV_VEC), y0 = (int)(yb * AQV_ROWS);
  floatv acc[AQV_OUTS][AQV_ROWS];
  _Pragma("unroll") for (int m = 0; m < AQV_OUTS; ++m)
    _Pragma("unroll") for (int r = 0; r < AQV_ROWS; ++r) acc[m][r] = (floatv)(0.0f);
  const int W = (int)iw, bx = x0 * AQV_S - AQV_P;  // input column of lane 0, tap column 0
  if (bx >= 0 && bx + AQV_REACH <= W) {
    for (uint c = 0; c < per_group_in; ++c, src += in_plane) {
      _Pragma("unroll") for (int t = 0; t < AQV_SPAN; ++t) {
        const int sy = y0 * AQV_S - AQV_P + t;
        if (sy < 0 || sy >= (int)ih) continue;  // a row of padding taps
        global const float* row = src + (size_t)sy * iw + bx;
        _Pragma("unroll") for (int j = 0; j < AQV_K; ++j) {
          const floatv v = AQV_TAP(row + j, global);
          _Pragma("unroll") for (int r = 0; r < AQV_ROWS; ++r) {
            const int i = t - r * AQV_S;
            if (i < 0 || i >= AQV_K) continue;
            const uint at = c * (AQV_K * AQV_K) + (uint)(i * AQV_K + j);
            _Pragma("unroll") for (int m = 0; m < AQV_OUTS; ++m) acc[m][r] = mad((floatv)(wo[m][at]), v, acc[m][r]);
          }
        }
      }
    }
  } else {
    float span[AQV_REACH + 2 * AQV_VEC];  // + the second vector a stride-2 tap reads
    for (int e = AQV_REACH; e < AQV_REACH + 2 * AQV_VEC; ++e) span[e] = 0.0f;
    for (uint c = 0; c < per_group_in; ++c, src += in_plane) {
      _Pragma("unroll 1") for (int t = 0; t < AQV_SPAN; ++t) {
        const int sy = y0 * AQV_S - AQV_P + t;
        if (sy < 0 || sy >= (int)ih) continue;
        global const float* row = src + (size_t)sy * iw;
        _Pragma("unroll 1") for (int e = 0; e < AQV_REACH; ++e) {
          const int sx = bx + e;
          span[e] = sx >= 0 && sx < W ? row[sx] : 0.0f;
        }
        _Pragma("unroll 1") for (int j = 0; j < AQV_K; ++j) {
          const floatv v = AQV_TAP(span + j, private);
          _Pragma("unroll") for (int r = 0; r < AQV_ROWS; ++r) {
            const int i = t - r * AQV_S;
            if (i < 0 || i >= AQV_K) continue;
            const uint at = c * (AQV_K * AQV_K) + (uint)(i * AQV_K + j);
            _Pragma("unroll") for (int m = 0; m < AQV_OUTS; ++m) acc[m][r] = mad((floatv)(wo[m][at]), v, acc[m][r]);
          }
        }
      }
    }
  }
  const uint valid = min((uint)AQV_VEC, ow - (uint)x0);
  _Pragma("unroll") for (int m = 0; m < AQV_OUTS; ++m) {
    if ((uint)m >= outs) continue;
    _Pragma("unroll") for (int r = 0; r < AQV_ROWS; ++r) {
      const uint y = (uint)(y0 + r);
      if (y >= oh) continue;
      const size_t at = (((size_t)n * out_channels + first_out + (uint)m) * oh + y) * ow + (uint)x0;
      floatv v = aqv_activate(acc[m][r] + (floatv)(bo[m]));
      if (valid == AQV_VEC) {
#if AQV_RESIDUAL
        v += AQV_VLOAD(residual + at);
#endif
        AQV_VSTORE(v, out + at);
      } else {
        float lanes[AQV_VEC];
        AQV_VSTORE(v, lanes);
        for (uint l = 0; l < valid; ++l) {
#if AQV_RESIDUAL
          out[at + l] = lanes[l] + residual[at + l];
#else
          out[at + l] = lanes[l];
#endif
        }
      }
    }
  }
}
