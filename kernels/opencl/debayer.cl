/* Bilinear demosaicing to BGR on OpenCL C 1.2: reference::debayer_bilinear (reference/debayer.cpp),
 * integer averages rounded half up, so that the output is the reference's bytes. Built by
 * host/src/opencl/cl_debayer.cpp with -cl-std=CL1.2. One work-item per output pixel: the interior formula
 * at (clamp(x, 1, w-2), clamp(y, 1, h-2)), so a border pixel copies its nearest interior pixel. `table` is
 * the layout's AQV_BAYER_TABLE_* (rectify_constants.h): colour 0 = B, 1 = G, 2 = R of pixel class
 * (x & 1, y & 1) at bits 2 * ((y & 1) * 2 + (x & 1)). */

uint colour_at(uint table, uint x, uint y) { return (table >> (2u * (((y & 1u) << 1) | (x & 1u)))) & 3u; }

kernel void debayer_bilinear(global const uchar* src, global uchar* dst, uint w, uint h, uint table) {
  const uint ox = (uint)get_global_id(0), oy = (uint)get_global_id(1);
  if (ox >= w || oy >= h) return;
  const uint x = clamp(ox, 1u, w - 2u), y = clamp(oy, 1u, h - 2u);
  global const uchar* mid = src + (size_t)y * w + x;
  global const uchar* up = mid - w;
  global const uchar* down = mid + w;
  const uint own = colour_at(table, x, y);
  uint bgr[3];
  if (own != 1u) { /* red or blue: green from the 4 edge neighbours, the other from the 4 corners */
    bgr[own] = mid[0];
    bgr[1] = (up[0] + down[0] + mid[-1] + mid[1] + 2u) >> 2;
    bgr[2u - own] = (up[-1] + up[1] + down[-1] + down[1] + 2u) >> 2;
  } else { /* green: each other colour from the pair of neighbours that has it */
    const uint across = colour_at(table, x + 1u, y);
    bgr[1] = mid[0];
    bgr[across] = (mid[-1] + mid[1] + 1u) >> 1;
    bgr[2u - across] = (up[0] + down[0] + 1u) >> 1;
  }
  global uchar* out = dst + ((size_t)oy * w + ox) * 3;
  out[0] = (uchar)bgr[0];
  out[1] = (uchar)bgr[1];
  out[2] = (uchar)bgr[2];
}
