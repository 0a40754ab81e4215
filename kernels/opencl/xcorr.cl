/* Batched cross-correlation on OpenCL C 1.2: reference::cross_correlate (reference/xcorr.cpp), depthwise
 * and up-channel, one template per search map or one shared by all. Built by host/src/opencl/cl_xcorr.cpp
 * with -cl-std=CL1.2 and:
 *   AQV_VEC            lanes of a vector in the CPU kernels (1, 2, 4, 8, 16)
 *   AQV_XCORR_UNROLL   vectors per plane in a work-item of xcorr_flat_* (independent accumulators)
 *   AQV_XCORR_KERNELS  up-channel kernels per work-item of xcorr_flat_up
 *   AQV_XCORR_PLANES   output planes per work-group in xcorr_tiled (up-channel; they share a search tile)
 * Tensors are [count][channels][h][w] floats; output plane p = n * planes + k of a map n. Plane (n, k)
 * sums, over `terms` channel terms (up-channel: every channel c, template kernel k * channels + c;
 * depthwise: one, channel k and template k), template x the search window. Any summation order is in
 * the contract (exact on integer-valued inputs whose partial sums stay below 2^24); products and sums are
 * separate roundings: contraction is off. */
#pragma OPENCL FP_CONTRACT OFF

#ifndef AQV_VEC
#define AQV_VEC 1
#endif
#ifndef AQV_XCORR_UNROLL
#define AQV_XCORR_UNROLL 1
#endif
#ifndef AQV_XCORR_KERNELS
#define AQV_XCORR_KERNELS 1
#endif
#ifndef AQV_XCORR_PLANES
#define AQV_XCORR_PLANES 1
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

#define AQV_XCORR_BLOCK (AQV_VEC * AQV_XCORR_UNROLL)

/* CPU devices (PoCL: a work-group is a loop on one core). The output plane is computed on the search
 * map's row pitch: wide index q = y * sw + x reads search[q + i * sw + j], so one work-item takes
 * AQV_XCORR_UNROLL vectors of consecutive q and every term is a broadcast weight times an unaligned
 * vector load (a 1-D correlation). Wide columns x >= ow are computed and dropped (tw - 1 of every sw);
 * the last block reads less than a block past the plane, inside the tensor's zeroed slack. Up-channel
 * work-items take KERNELS = AQV_XCORR_KERNELS kernels of one map at once, so that each search vector
 * loaded feeds all of them; depthwise ones one plane (KERNELS = 1). The accumulator loops have constant
 * trip counts and are unrolled, so that the accumulators stay in registers. */
#define AQV_FLAT_BODY(KERNELS)                                                                            \
  floatv acc[KERNELS][AQV_XCORR_UNROLL];                                                                  \
  global const float* t[KERNELS];                                                                         \
  _Pragma("unroll") for (int m = 0; m < KERNELS; ++m) {                                                   \
    _Pragma("unroll") for (int u = 0; u < AQV_XCORR_UNROLL; ++u) acc[m][u] = (floatv)(0.0f);              \
    /* A group's planes past `planes` repeat the last plane and are not stored. */                        \
    const uint k = min(k0 + (uint)m, planes - 1u);                                                        \
    t[m] = templ + (size_t)n * templ_map + (size_t)(up ? k * channels : k) * th * tw;                     \
  }                                                                                                       \
  const uint terms = up ? channels : 1u;                                                                  \
  const size_t plane = (size_t)sh * sw;                                                                   \
  const uint kernel_size = th * tw;                                                                       \
  global const float* s = search + ((size_t)n * channels + (up ? 0u : k0)) * plane + q0;                 \
  for (uint c = 0; c < terms; ++c, s += plane)                                                            \
    for (uint i = 0; i < th; ++i) {                                                                       \
      global const float* row = s + (size_t)i * sw;                                                       \
      const uint at = c * kernel_size + i * tw;                                                           \
      for (uint j = 0; j < tw; ++j) {                                                                     \
        floatv v[AQV_XCORR_UNROLL];                                                                       \
        _Pragma("unroll") for (int u = 0; u < AQV_XCORR_UNROLL; ++u) v[u] = AQV_VLOAD(row + j + u * AQV_VEC); \
        _Pragma("unroll") for (int m = 0; m < KERNELS; ++m) {                                             \
          const floatv w = (floatv)(t[m][at + j]);                                                        \
          _Pragma("unroll") for (int u = 0; u < AQV_XCORR_UNROLL; ++u) acc[m][u] += w * v[u];             \
        }                                                                                                 \
      }                                                                                                   \
    }                                                                                                     \
  /* Copy the valid wide positions to the ow-pitched output run by run: the valid part of each output  \
   * row the block touches, then skip the dropped columns. */                                             \
  _Pragma("unroll") for (int m = 0; m < KERNELS; ++m) {                                                   \
    float lanes[AQV_XCORR_BLOCK];                                                                         \
    _Pragma("unroll") for (int u = 0; u < AQV_XCORR_UNROLL; ++u) AQV_VSTORE(acc[m][u], lanes + u * AQV_VEC); \
    if (k0 + (uint)m >= planes) continue;                                                                 \
    global float* o = out + ((size_t)n * planes + k0 + (uint)m) * oh * ow;                                \
    uint y = q0 / sw, x = q0 % sw, l = 0;                                                                 \
    while (l < AQV_XCORR_BLOCK && y < oh) {                                                               \
      if (x < ow) {                                                                                       \
        const uint run = min(ow - x, AQV_XCORR_BLOCK - l);                                                \
        global float* dst = o + y * ow + x;                                                               \
        for (uint e = 0; e < run; ++e) dst[e] = lanes[l + e];                                             \
        l += run;                                                                                         \
        x += run;                                                                                         \
      }                                                                                                   \
      l += sw - x;                                                                                        \
      x = 0;                                                                                              \
      ++y;                                                                                                \
    }                                                                                                     \
  }

/* Work-item (b, g): block b (AQV_XCORR_BLOCK wide positions; blocks = ceil(((oh - 1) * sw + ow) /
 * AQV_XCORR_BLOCK)) of plane group g = n * plane_groups + k0 / per_group (per_group: AQV_XCORR_KERNELS
 * up-channel, 1 depthwise). */
#define AQV_FLAT_PARAMS                                                                                        \
  global const float *templ, global const float *search, global float *out, uint channels, uint planes, uint maps, \
      uint th, uint tw, uint sh, uint sw, uint oh, uint ow, uint templ_map, uint blocks, uint plane_groups

kernel void xcorr_flat_up(AQV_FLAT_PARAMS) {
  const uint b = (uint)get_global_id(0), g = (uint)get_global_id(1);
  if (b >= blocks || g >= maps * plane_groups) return;
  const uint n = g / plane_groups, k0 = (g % plane_groups) * AQV_XCORR_KERNELS, q0 = b * AQV_XCORR_BLOCK;
  const uint up = 1u;
  AQV_FLAT_BODY(AQV_XCORR_KERNELS)
}

kernel void xcorr_flat_dw(AQV_FLAT_PARAMS) {
  const uint b = (uint)get_global_id(0), g = (uint)get_global_id(1);
  if (b >= blocks || g >= maps * plane_groups) return;
  const uint n = g / plane_groups, k0 = g % plane_groups, q0 = b * AQV_XCORR_BLOCK;
  const uint up = 0u;
  AQV_FLAT_BODY(1)
}

/* GPUs: a work-group of tile_x x tile_y work-items computes a tile of outputs, one per work-item, for
 * AQV_XCORR_PLANES planes of one map (up-channel: their kernels share each channel's search tile;
 * depthwise: one plane). Per channel term the group stages the search tile (tile + template - 1 per
 * side, zeros past the map) and the planes' template kernels in local memory.
 * Work-group (gx, gy, g): output tile (gx, gy) of map g / plane_groups, planes from (g % plane_groups) x P
 * (P = AQV_XCORR_PLANES up-channel, 1 depthwise). */
kernel void xcorr_tiled(global const float* templ, global const float* search, global float* out, local float* tile,
                        local float* weights, uint channels, uint planes, uint th, uint tw, uint sh, uint sw, uint oh,
                        uint ow, uint templ_map, uint up, uint plane_groups) {
  const uint lx = (uint)get_local_id(0), ly = (uint)get_local_id(1);
  const uint tile_x = (uint)get_local_size(0), tile_y = (uint)get_local_size(1);
  const uint lid = ly * tile_x + lx, group = tile_x * tile_y;
  const uint x0 = (uint)get_group_id(0) * tile_x, y0 = (uint)get_group_id(1) * tile_y;
  const uint n = (uint)get_group_id(2) / plane_groups;
  const uint per_group = up ? (uint)AQV_XCORR_PLANES : 1u;
  const uint k0 = ((uint)get_group_id(2) % plane_groups) * per_group;
  const uint tile_w = tile_x + tw - 1u, tile_h = tile_y + th - 1u, tile_n = tile_w * tile_h;
  const uint kernel_size = th * tw;
  float acc[AQV_XCORR_PLANES];
  for (int b = 0; b < AQV_XCORR_PLANES; ++b) acc[b] = 0.0f;
  const uint terms = up ? channels : 1u;
  const size_t plane = (size_t)sh * sw;
  for (uint c = 0; c < terms; ++c) {
    const uint sc = up ? c : k0;
    global const float* s = search + ((size_t)n * channels + sc) * plane;
    for (uint e = lid; e < tile_n; e += group) {
      const uint sy = y0 + e / tile_w, sx = x0 + e % tile_w;
      tile[e] = sy < sh && sx < sw ? s[(size_t)sy * sw + sx] : 0.0f;
    }
    for (uint e = lid; e < per_group * kernel_size; e += group) {
      const uint b = e / kernel_size, k = k0 + b;
      const uint tc = up ? k * channels + c : k;
      weights[e] = k < planes ? templ[(size_t)n * templ_map + (size_t)tc * kernel_size + e % kernel_size] : 0.0f;
    }
    barrier(CLK_LOCAL_MEM_FENCE);
    for (uint i = 0; i < th; ++i)
      for (uint j = 0; j < tw; ++j) {
        const float v = tile[(ly + i) * tile_w + lx + j];
        for (int b = 0; b < AQV_XCORR_PLANES; ++b)
          if ((uint)b < per_group) acc[b] += weights[(uint)b * kernel_size + i * tw + j] * v;
      }
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  const uint x = x0 + lx, y = y0 + ly;
  if (x >= ow || y >= oh) return;
  for (int b = 0; b < AQV_XCORR_PLANES; ++b) {
    const uint k = k0 + (uint)b;
    if ((uint)b < per_group && k < planes) out[((size_t)n * planes + k) * oh * ow + (size_t)y * ow + x] = acc[b];
  }
}
