/* Bilinear remapping in fixed point on OpenCL C 1.2: reference::remap_bilinear (reference/remap.cpp),
 * integer arithmetic, so that the output is the reference's bytes. Built by host/src/opencl/cl_remap.cpp
 * with -cl-std=CL1.2 and the specialisation macro
 *   AQV_RM_CHANNELS  interleaved samples per pixel, 1 to 4
 * One work-item per output pixel, all its channels; images are tightly packed rows. The maps: xy holds
 * the int16 source x, y of every output pixel, frac its (fy << 5) | fx (OpenCV's CV_16SC2 + CV_16UC1). */
#include "rectify_constants.h"

#ifndef AQV_RM_CHANNELS
#define AQV_RM_CHANNELS 1
#endif
#if AQV_RM_CHANNELS < 1 || AQV_RM_CHANNELS > 4
#error "AQV_RM_CHANNELS must be 1 to 4"
#endif

#define C AQV_RM_CHANNELS

kernel void remap_bilinear(global const uchar* src, global const short* xy, global const ushort* frac, global uchar* dst,
                           uint in_w, uint in_h, uint out_w, uint out_h) {
  const uint x = (uint)get_global_id(0), y = (uint)get_global_id(1);
  if (x >= out_w || y >= out_h) return;
  const size_t i = (size_t)y * out_w + x;
  const int sx = xy[2 * i], sy = xy[2 * i + 1];
  const uint f = frac[i];
  const uint t = AQV_REMAP_TAB_SIZE;
  const uint fx = f & (t - 1u), fy = f >> AQV_REMAP_INTER_BITS;
  const uint w[4] = {(t - fx) * (t - fy) * AQV_REMAP_WEIGHT_SCALE, fx * (t - fy) * AQV_REMAP_WEIGHT_SCALE,
                     (t - fx) * fy * AQV_REMAP_WEIGHT_SCALE, fx * fy * AQV_REMAP_WEIGHT_SCALE};
  uint sum[C];
  for (int c = 0; c < C; ++c) sum[c] = 0u;
  for (int k = 0; k < 4; ++k) {
    const int u = sx + (k & 1), v = sy + (k >> 1);
    if ((uint)u >= in_w || (uint)v >= in_h) continue; /* outside: a sample of 0 */
    global const uchar* p = src + ((size_t)v * in_w + (uint)u) * C;
    for (int c = 0; c < C; ++c) sum[c] += w[k] * p[c];
  }
  global uchar* out = dst + i * C;
  for (int c = 0; c < C; ++c) out[c] = (uchar)((sum[c] + (1u << (AQV_REMAP_COEF_BITS - 1))) >> AQV_REMAP_COEF_BITS);
}
