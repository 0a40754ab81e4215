/* Area-mean downscaling on OpenCL C 1.2: reference::downscale_area (reference/downscale.cpp), integer
 * arithmetic, so that the output is the reference's bytes. Built by host/src/opencl/cl_downscale.cpp
 * with -cl-std=CL1.2 and these specialisation macros (the loops then have constant trip counts):
 *   AQV_DS_FACTOR    f in [1, AQV_DOWNSCALE_MAX_FACTOR]: each output sample is the rounded mean of an
 *                    f x f block, (sum + f * f / 2) / (f * f)
 *   AQV_DS_CHANNELS  interleaved samples per pixel, 1 to 4
 * One work-item per output pixel, all its channels; images are tightly packed rows. */
#include "region_constants.h"

#ifndef AQV_DS_FACTOR
#define AQV_DS_FACTOR 2
#endif
#ifndef AQV_DS_CHANNELS
#define AQV_DS_CHANNELS 1
#endif
#if AQV_DS_FACTOR < 1 || AQV_DS_FACTOR > AQV_DOWNSCALE_MAX_FACTOR
#error "AQV_DS_FACTOR out of range"
#endif
#if AQV_DS_CHANNELS < 1 || AQV_DS_CHANNELS > 4
#error "AQV_DS_CHANNELS must be 1 to 4"
#endif

#define F AQV_DS_FACTOR
#define C AQV_DS_CHANNELS

/* src: in_w x (>= out_h * f) pixels; dst: out_w x out_h. Input columns and rows past out * f are not read,
 * as in the reference (the output size is the floor). */
kernel void downscale_area(global const uchar* src, global uchar* dst, uint in_w, uint out_w, uint out_h) {
  const uint x = (uint)get_global_id(0), y = (uint)get_global_id(1);
  if (x >= out_w || y >= out_h) return;
  const size_t in_row = (size_t)in_w * C;
  global const uchar* block = src + (size_t)y * F * in_row + (size_t)x * F * C;
  uint sum[C];
  for (int c = 0; c < C; ++c) sum[c] = 0u;
  for (int dy = 0; dy < F; ++dy) {
    global const uchar* row = block + (size_t)dy * in_row;
    for (int dx = 0; dx < F; ++dx)
      for (int c = 0; c < C; ++c) sum[c] += row[dx * C + c];
  }
  const uint count = (uint)(F * F);
  global uchar* out = dst + ((size_t)y * out_w + x) * C;
  for (int c = 0; c < C; ++c) out[c] = (uchar)((sum[c] + count / 2u) / count);
}
