/* Background models (GMM and GBM moving-target detection) on OpenCL C 1.2: reference::gmm_pixel and
 * reference::gbm_pixel (reference/include/aquavis/reference/background_pixel.hpp), operation for
 * operation, so that weights, variances, means and masks are the reference's bits. Built by
 * host/src/opencl/cl_background.cpp with -cl-std=CL1.2 and these specialisation macros:
 *   AQV_BG_METHOD      AQV_BG_METHOD_GMM or AQV_BG_METHOD_GBM
 *   AQV_BG_COMPONENTS  K, the mixture components (1 for GBM)
 *   AQV_BG_CHANNELS    C, 1 (grey) or 3 (B,G,R) bytes per pixel
 *   AQV_VEC            lanes per work-item (1, 2, 4, 8 or 16): adjacent pixels of the flat pixel index
 *                      i = y * w + x. The last work-item of an image whose pixel count is not a multiple
 *                      of AQV_VEC gathers with the index clamped to the last pixel and stores only its
 *                      own pixels (a separate inlined copy of the body, so full work-items carry no
 *                      per-lane tail code).
 *   AQV_BG_SORT_EXIT   optional, default 1 in grey, 0 in colour: end a sort step's inner loop once no
 *                      lane moves (any()); the values are the same either way.
 *   AQV_BG_SHADOWS     optional, default 0; 1: foreground shadows (reference::gmm_shadow / gbm_shadow, on
 *                      the updated model) get the mask byte shadow_label instead of 255.
 * The state is in the reference's planes: weight [k][i], variance [k][i], mean [k][c][i], n pixels each,
 * `stride` floats apart (the host pads the planes: see cl_background.cpp).
 * The frame's learning-rate constants come from reference::background_constants, computed on the host.
 *
 * The per-pixel branches of the reference become per-lane selects (the same values in every lane that
 * takes them): the hit is a mask per component that moves with its component through the insertion
 * sort, and the sort's `break` becomes a mask that, once clear, stays clear for the rest of the inner
 * loop. Every float that is stored or compared is computed by the reference's expression, in its order.
 * The host builds without -cl-fast-relaxed-math and -cl-mad-enable, and contraction into fma/mad is
 * switched off below: only correctly rounded add, sub and mul. No division, no sqrt.
 *
 * Measurements that chose the CPU-device (PoCL 3.1, AVX-512, this 2-core AMD EPYC) form, 640x480 K = 4,
 * kernel time alone, one PoCL thread, ms (a loaded machine: compare within a row):
 *                                                       grey   colour
 *   before: helpers called, loops rolled, vec = 16        2.5     4.1
 *   every component/channel/sort loop `#pragma unroll`    1.22    2.6   (the arrays become registers)
 *   helpers always_inline (PoCL called them, vectors
 *   passed through memory)                                0.78    1.75
 *   full / tail work-items as separate copies             0.78    1.49
 *   planes padded by the host (a cache line's stagger;
 *   one run, before -> after: 0.95 -> 0.87, 1.69 -> 1.38)  0.75    1.38
 *   vec = 8 instead of 16, all of the above               1.04    level (1.59-1.64 vs 1.64-1.71 one
 *                                                                 thread; bench, 2 threads: either way
 *                                                                 in the noise): 16 kept for both
 *   the sort's early exit (grey 0.771 -> 0.754; colour 1.79 -> 1.82): grey only, as on the CPU.
 *   local size 32, 64, 256: level (8: +12%); kept 64.
 * bench --stages gmm --sizes 640x480 (upload + update + download, 2 threads, medians, same session;
 * CPU backend with OMP_PROC_BIND=true): grey 2.78 -> 0.89 ms (CPU 0.62), colour 4.1 -> 1.57 ms (CPU 1.7
 * on a quiet moment). */
#pragma OPENCL FP_CONTRACT OFF

#include "background_constants.h"

#ifndef AQV_BG_METHOD
#define AQV_BG_METHOD AQV_BG_METHOD_GMM
#endif
#ifndef AQV_BG_COMPONENTS
#define AQV_BG_COMPONENTS 4
#endif
#ifndef AQV_BG_CHANNELS
#define AQV_BG_CHANNELS 1
#endif
#ifndef AQV_VEC
#define AQV_VEC 1
#endif
#ifndef AQV_BG_SHADOWS
#define AQV_BG_SHADOWS 0
#endif

/* The insertion sort's early exit: a step after which no lane moves ends that j. On by default in grey;
 * colour is level or slower with it (see the top comment). */
#ifndef AQV_BG_SORT_EXIT
#define AQV_BG_SORT_EXIT (AQV_BG_CHANNELS == 1)
#endif

#define K AQV_BG_COMPONENTS
#define C AQV_BG_CHANNELS

#if AQV_BG_METHOD == AQV_BG_METHOD_GMM && (K < 1 || K > AQV_GMM_MAX_COMPONENTS)
#error "AQV_BG_COMPONENTS out of range"
#endif
#if AQV_BG_METHOD == AQV_BG_METHOD_GBM && K != 1
#error "GBM has one component"
#endif
#if C != 1 && C != 3
#error "AQV_BG_CHANNELS must be 1 or 3"
#endif

/* ---------------------------------------------------------------------------------------------------- */
/* Lane types. Masks are intv: comparisons give 1/0 on scalars and -1/0 on vectors; &, | and ! keep that
 * form in both cases, and select() takes either.                                                        */

#define AQV_CAT_(a, b) a##b
#define AQV_CAT(a, b) AQV_CAT_(a, b)
#if AQV_VEC == 1
typedef float floatv;
typedef int intv;
typedef uchar ucharv;
#define AQV_VLOAD(p) (*(p))
#define AQV_VSTORE(v, p) (*(p) = (v))
#define AQV_CONVERT_FLOATV convert_float
#define AQV_MASK_BYTES(m) ((uchar)((m) ? 255 : 0))
#define AQV_ANY(m) (m)
#elif AQV_VEC == 2 || AQV_VEC == 4 || AQV_VEC == 8 || AQV_VEC == 16
typedef AQV_CAT(float, AQV_VEC) floatv;
typedef AQV_CAT(int, AQV_VEC) intv;
typedef AQV_CAT(uchar, AQV_VEC) ucharv;
#define AQV_VLOAD(p) AQV_CAT(vload, AQV_VEC)(0, (p))
#define AQV_VSTORE(v, p) AQV_CAT(vstore, AQV_VEC)((v), 0, (p))
#define AQV_CONVERT_FLOATV AQV_CAT(convert_float, AQV_VEC)
#define AQV_MASK_BYTES(m) AQV_CAT(convert_uchar, AQV_VEC)((m) & 255)
#define AQV_ANY(m) any(m)
#else
#error "AQV_VEC must be 1, 2, 4, 8 or 16"
#endif

#define AQV_TRUE ((intv)(-1))

/* Helpers are always inlined: PoCL (LLVM) otherwise calls them, passing vectors through memory. */
#define AQV_INLINE inline __attribute__((always_inline))

/* One float plane's AQV_VEC lanes from pixel i0 on; `full`: all lanes are pixels of the image. */
AQV_INLINE floatv load_lanes(__global const float* plane, uint i0, uint n, int full) {
#if AQV_VEC == 1
  (void)n;
  (void)full;
  return plane[i0];
#else
  if (full) return AQV_VLOAD(plane + i0);
  float t[AQV_VEC];
  #pragma unroll
  for (int l = 0; l < AQV_VEC; ++l) t[l] = plane[min(i0 + (uint)l, n - 1u)];
  return AQV_VLOAD(t);
#endif
}

AQV_INLINE void store_lanes(floatv v, __global float* plane, uint i0, uint n, int full) {
#if AQV_VEC == 1
  (void)n;
  (void)full;
  plane[i0] = v;
#else
  if (full) {
    AQV_VSTORE(v, plane + i0);
    return;
  }
  float t[AQV_VEC];
  AQV_VSTORE(v, t);
  #pragma unroll
  for (int l = 0; l < AQV_VEC; ++l)
    if (i0 + (uint)l < n) plane[i0 + (uint)l] = t[l];
#endif
}

AQV_INLINE void store_mask_bytes(ucharv bytes, __global uchar* mask, uint i0, uint n, int full) {
#if AQV_VEC == 1
  (void)n;
  (void)full;
  mask[i0] = bytes;
#else
  if (full) {
    AQV_VSTORE(bytes, mask + i0);
    return;
  }
  uchar t[AQV_VEC];
  AQV_VSTORE(bytes, t);
  #pragma unroll
  for (int l = 0; l < AQV_VEC; ++l)
    if (i0 + (uint)l < n) mask[i0 + (uint)l] = t[l];
#endif
}

/* The mask bytes: 255 where foreground, 0 elsewhere; with shadows, shadow_label where shadow (a subset
 * of foreground). */
AQV_INLINE void store_mask(intv foreground, __global uchar* mask, uint i0, uint n, int full) {
  store_mask_bytes(AQV_MASK_BYTES(foreground), mask, i0, n, full);
}

#if AQV_BG_SHADOWS
AQV_INLINE void store_mask_shadows(intv foreground, intv shadow, uint shadow_label, __global uchar* mask, uint i0, uint n,
                                   int full) {
  /* select() takes the scalar masks (1/0) and the vector masks (-1/0) alike. */
  const intv bytes = select(select((intv)0, (intv)255, foreground), (intv)(int)shadow_label, shadow);
#if AQV_VEC == 1
  store_mask_bytes((uchar)bytes, mask, i0, n, full);
#else
  store_mask_bytes(AQV_CAT(convert_uchar, AQV_VEC)(bytes), mask, i0, n, full);
#endif
}

/* reference::shadow_of, per lane: num = x.mu, den = mu.mu; den > 0, num <= den, num >= tau den and
 * sum_c (num mu_c - den x_c)^2 < ((d^2 var) num) num. No division. */
AQV_INLINE intv shadow_of(const floatv* x, const floatv* mu, floatv var, float tau, float match2) {
  floatv num = (floatv)0.0f, den = (floatv)0.0f;
  #pragma unroll
  for (int c = 0; c < C; ++c) {
    num = num + x[c] * mu[c];
    den = den + mu[c] * mu[c];
  }
  const intv bright = (den > 0.0f) & (num <= den) & (num >= tau * den);
  floatv dist = (floatv)0.0f;
  #pragma unroll
  for (int c = 0; c < C; ++c) {
    const floatv e = num * mu[c] - den * x[c];
    dist = dist + e * e;
  }
  return bright & (dist < match2 * var * num * num);
}
#endif

/* The pixels' samples as floats: x[c] lane l = frame[(i0 + l) * C + c]. */
AQV_INLINE void load_samples(__global const uchar* frame, uint i0, uint n, int full, floatv* x) {
#if C == 1
#if AQV_VEC == 1
  (void)n;
  (void)full;
  x[0] = convert_float(frame[i0]);
#else
  if (full) {
    x[0] = AQV_CONVERT_FLOATV(AQV_VLOAD(frame + i0));
  } else {
    uchar t[AQV_VEC];
    #pragma unroll
    for (int l = 0; l < AQV_VEC; ++l) t[l] = frame[min(i0 + (uint)l, n - 1u)];
    x[0] = AQV_CONVERT_FLOATV(AQV_VLOAD(t));
  }
#endif
#else /* C == 3 */
#if AQV_VEC == 1
  (void)n;
  (void)full;
  #pragma unroll
  for (int c = 0; c < C; ++c) x[c] = convert_float(frame[i0 * 3u + (uint)c]);
#else
  uchar t[3 * AQV_VEC];
  if (full) {
    #pragma unroll
    for (int q = 0; q < 3; ++q) AQV_VSTORE(AQV_VLOAD(frame + i0 * 3u + (uint)(q * AQV_VEC)), t + q * AQV_VEC);
  } else {
    #pragma unroll
    for (int l = 0; l < AQV_VEC; ++l) {
      const uint p = min(i0 + (uint)l, n - 1u) * 3u;
      #pragma unroll
      for (int c = 0; c < 3; ++c) t[3 * l + c] = frame[p + (uint)c];
    }
  }
  #pragma unroll
  for (int c = 0; c < 3; ++c) {
    float f[AQV_VEC];
    #pragma unroll
    for (int l = 0; l < AQV_VEC; ++l) f[l] = convert_float(t[3 * l + c]);
    x[c] = AQV_VLOAD(f);
  }
#endif
#endif
}

/* ---------------------------------------------------------------------------------------------------- */
/* One frame: update every pixel's model and classify it. One work-item per AQV_VEC adjacent pixels.   */

AQV_INLINE void update_pixels(__global const uchar* frame, __global uchar* mask, __global float* weight,
                              __global float* variance, __global float* mean, uint n, uint stride, float alpha,
                              float match2, float ratio, float var0, float var_min, float weight0, float foreground_factor,
                              float shadow_tau, uint shadow_label, uint i0, int full) {
  floatv x[C];
  load_samples(frame, i0, n, full, x);

#if AQV_BG_METHOD == AQV_BG_METHOD_GMM
  (void)foreground_factor;
  floatv w[K], var[K], mu[K][C], d2[K];
  intv hit[K];
  #pragma unroll
  for (int j = 0; j < K; ++j) {
    w[j] = load_lanes(weight + (uint)j * stride, i0, n, full);
    var[j] = load_lanes(variance + (uint)j * stride, i0, n, full);
    #pragma unroll
    for (int c = 0; c < C; ++c) mu[j][c] = load_lanes(mean + (uint)(j * C + c) * stride, i0, n, full);
  }
  /* 1. The first used component, in sorted order, within d^2 var. */
  intv found = (intv)0;
  #pragma unroll
  for (int j = 0; j < K; ++j) {
    d2[j] = (floatv)0.0f;
    #pragma unroll
    for (int c = 0; c < C; ++c) {
      const floatv diff = x[c] - mu[j][c];
      d2[j] = d2[j] + diff * diff;
    }
    hit[j] = (w[j] > 0.0f) & (d2[j] < match2 * var[j]) & !found;
    found = found | hit[j];
  }
  if (alpha > 0.0f) {
    /* 2. Weights of the used components; the hit learns; no hit: the last component is replaced. */
    #pragma unroll
    for (int j = 0; j < K; ++j) {
      floatv nw = select(w[j] - alpha * w[j], w[j] + alpha * (1.0f - w[j]), hit[j]);
      nw = select(nw, (floatv)0.0f, nw < AQV_GMM_MIN_WEIGHT);
      w[j] = select(w[j], nw, w[j] > 0.0f);
    }
    #pragma unroll
    for (int j = 0; j < K; ++j) {
      /* d2[j] is the hit's sum of squared differences: the means have not changed since step 1. */
      floatv v = var[j] + alpha * (d2[j] - var[j]);
      v = select((floatv)var_min, v, v > var_min);
      var[j] = select(var[j], v, hit[j]);
      #pragma unroll
      for (int c = 0; c < C; ++c) {
        floatv m = mu[j][c] + alpha * (x[c] - mu[j][c]);
        m = select(m, (floatv)0.0f, m < AQV_BG_MIN_MEAN);
        mu[j][c] = select(mu[j][c], m, hit[j]);
      }
    }
    {
      const intv miss = !found;
      w[K - 1] = select(w[K - 1], (floatv)weight0, miss);
      var[K - 1] = select(var[K - 1], (floatv)var0, miss);
      #pragma unroll
      for (int c = 0; c < C; ++c) mu[K - 1][c] = select(mu[K - 1][c], x[c], miss);
      hit[K - 1] = hit[K - 1] | miss;
    }
    /* Stable insertion sort by fitness, descending: i moves before i-1 iff w_i^2 var_(i-1) > w_(i-1)^2 var_i;
     * a lane whose comparison fails stops moving for the rest of this j (the reference's break). */
    #pragma unroll
    for (int j = 1; j < K; ++j) {
      intv moving = AQV_TRUE;
      #pragma unroll
      for (int i = j; i > 0; --i) {
        const floatv a = w[i] * w[i] * var[i - 1], b = w[i - 1] * w[i - 1] * var[i];
        moving = moving & (a > b);
#if AQV_BG_SORT_EXIT
        if (!AQV_ANY(moving)) break; /* no lane moves further: the rest of this j is a no-op */
#endif
        const floatv tw = w[i], tv = var[i];
        w[i] = select(w[i], w[i - 1], moving);
        w[i - 1] = select(w[i - 1], tw, moving);
        var[i] = select(var[i], var[i - 1], moving);
        var[i - 1] = select(var[i - 1], tv, moving);
        #pragma unroll
        for (int c = 0; c < C; ++c) {
          const floatv tm = mu[i][c];
          mu[i][c] = select(mu[i][c], mu[i - 1][c], moving);
          mu[i - 1][c] = select(mu[i - 1][c], tm, moving);
        }
        const intv th = hit[i];
        hit[i] = select(hit[i], hit[i - 1], moving);
        hit[i - 1] = select(hit[i - 1], th, moving);
      }
    }
    #pragma unroll
    for (int j = 0; j < K; ++j) {
      store_lanes(w[j], weight + (uint)j * stride, i0, n, full);
      store_lanes(var[j], variance + (uint)j * stride, i0, n, full);
      #pragma unroll
      for (int c = 0; c < C; ++c) store_lanes(mu[j][c], mean + (uint)(j * C + c) * stride, i0, n, full);
    }
  }
  /* 3. Background iff the weights sorted before the pixel's component are <= T * (all weights). */
  floatv total = (floatv)0.0f, before = (floatv)0.0f;
  intv matched = (intv)0; /* (not `any`: that is OpenCL's any()) */
  #pragma unroll
  for (int j = 0; j < K; ++j) {
    before = select(before, total, hit[j]);
    total = total + w[j];
    matched = matched | hit[j];
  }
  const intv foreground = !matched | (before > ratio * total);
#if AQV_BG_SHADOWS
  /* 4. Shadows (reference::gmm_shadow) of the foreground lanes, on the updated model: the background
   * components are j while the weights sorted before j are <= ratio * total (`open`: the reference's
   * early return, once clear stays clear). */
  if (AQV_ANY(foreground)) {
    floatv sum = (floatv)0.0f;
    intv open = foreground, shadow = (intv)0;
    #pragma unroll
    for (int j = 0; j < K; ++j) {
      open = open & !(sum > ratio * total);
      shadow = shadow | (open & shadow_of(x, mu[j], var[j], shadow_tau, match2));
      sum = sum + w[j];
    }
    store_mask_shadows(foreground, shadow, shadow_label, mask, i0, n, full);
  } else {
    store_mask(foreground, mask, i0, n, full);
  }
#else
  (void)shadow_tau;
  (void)shadow_label;
  store_mask(foreground, mask, i0, n, full);
#endif

#else /* GBM */
  (void)weight0;
  floatv w = load_lanes(weight, i0, n, full);
  floatv var = load_lanes(variance, i0, n, full);
  floatv mu[C];
  #pragma unroll
  for (int c = 0; c < C; ++c) mu[c] = load_lanes(mean + (uint)c * stride, i0, n, full);
  const intv first = !(w > 0.0f); /* the first frame this pixel sees is its background */
  floatv d2 = (floatv)0.0f;
  #pragma unroll
  for (int c = 0; c < C; ++c) {
    const floatv diff = x[c] - mu[c];
    d2 = d2 + diff * diff;
  }
  const intv foreground = !(d2 < match2 * var) & !first;
  if (alpha > 0.0f) {
    const floatv rate = select((floatv)alpha, (floatv)(alpha * foreground_factor), foreground);
    #pragma unroll
    for (int c = 0; c < C; ++c) {
      floatv m = mu[c] + rate * (x[c] - mu[c]);
      m = select(m, (floatv)0.0f, m < AQV_BG_MIN_MEAN);
      mu[c] = select(m, x[c], first);
      store_lanes(mu[c], mean + (uint)c * stride, i0, n, full);
    }
    floatv v = var + rate * (d2 - var);
    v = select((floatv)var_min, v, v > var_min);
    var = select(v, (floatv)var0, first);
    w = select(w, (floatv)1.0f, first);
    store_lanes(w, weight, i0, n, full);
    store_lanes(var, variance, i0, n, full);
  }
#if AQV_BG_SHADOWS
  store_mask_shadows(foreground, foreground & shadow_of(x, mu, var, shadow_tau, match2), shadow_label, mask, i0, n, full);
#else
  (void)shadow_tau;
  (void)shadow_label;
  store_mask(foreground, mask, i0, n, full);
#endif
#endif
}

/* One work-item per AQV_VEC adjacent pixels; `full` is a constant in each call, so that the image's
 * last, partial work-item alone carries the gathers and the per-lane stores. */
__kernel void background_update(__global const uchar* frame, __global uchar* mask, __global float* weight,
                                __global float* variance, __global float* mean, uint n, uint stride, float alpha,
                                float match2, float ratio, float var0, float var_min, float weight0,
                                float foreground_factor, float shadow_tau, uint shadow_label) {
  const uint g = (uint)get_global_id(0);
  if (g >= (n + (uint)(AQV_VEC - 1)) / (uint)AQV_VEC) return;
  const uint i0 = g * (uint)AQV_VEC;
  if (n - i0 >= (uint)AQV_VEC)
    update_pixels(frame, mask, weight, variance, mean, n, stride, alpha, match2, ratio, var0, var_min, weight0, foreground_factor,
                  shadow_tau, shadow_label, i0, 1);
  else
    update_pixels(frame, mask, weight, variance, mean, n, stride, alpha, match2, ratio, var0, var_min, weight0, foreground_factor,
                  shadow_tau, shadow_label, i0, 0);
}
