// Background model update and classification, bit-identical to reference::gmm_pixel / gbm_pixel
// (reference/include/aquavis/reference/background_pixel.hpp). One invocation per pixel: it loads the
// pixel's components from the state planes (weight [k][i], variance [k][i], mean [k][c][i], i = y*w+x),
// updates them as the reference does, operation by operation, stores them back (only when it learns),
// and classifies the pixel. The mask bytes of 4 consecutive pixels (the same workgroup: its size is a
// multiple of 4) meet in shared memory and are written as one uint word by the first of the four.
// Every float value is `precise` (no contraction into FMA); no division, no sqrt, no min/max: the
// comparisons are the reference's, in the same form (`!(a > b)`, `<`, `? :`), so ties go the same way.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "background_abi.h"
#include "background_constants.h"

layout(local_size_x_id = AQV_BG_SPEC_LOCAL_SIZE) in;                 // a multiple of 4
layout(constant_id = AQV_BG_SPEC_CHANNELS) const uint C = 1;         // channels, 1 or 3
layout(constant_id = AQV_BG_SPEC_COMPONENTS) const uint K = 4;       // components: 3..5 for GMM, 1 for GBM
layout(constant_id = AQV_BG_SPEC_METHOD) const uint METHOD = AQV_BG_METHOD_GMM;
layout(constant_id = AQV_BG_SPEC_SHADOWS) const uint SHADOWS = 0;  // 1: foreground shadows get pc.shadow_label

layout(push_constant) uniform Push { AQV_BG_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

layout(std430, binding = AQV_BG_BINDING_FRAME) readonly buffer Frame { uint frame_words[]; };  // u8, C channels, tight rows
layout(std430, binding = AQV_BG_BINDING_MASK) writeonly buffer Mask { uint mask_words[]; };   // u8, 1 channel
layout(std430, binding = AQV_BG_BINDING_WEIGHT) buffer Weight { float weight[]; };             // [k][i]
layout(std430, binding = AQV_BG_BINDING_VARIANCE) buffer Variance { float variance[]; };       // [k][i]
layout(std430, binding = AQV_BG_BINDING_MEAN) buffer Mean { float mean[]; };                   // [k][c][i]

shared uint mask_bytes[gl_WorkGroupSize.x];

uint item_index() {
  return (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
}

uint frame_byte(uint b) { return (frame_words[b >> 2] >> ((b & 3u) * 8u)) & 0xffu; }

// reference::shadow_of: whether the pixel is a shadow of the component with means mu[o + c] and variance
// var (num = x.mu, den = mu.mu; den > 0, num <= den, num >= tau den, sum_c (num mu_c - den x_c)^2 <
// ((d^2 var) num) num). No division.
bool shadow_of(const float x[3], const float mu[AQV_GMM_MAX_COMPONENTS * 3], const uint o, const float var) {
  precise float num = 0.0, den = 0.0;
  for (uint c = 0u; c < C; ++c) {
    num = num + x[c] * mu[o + c];
    den = den + mu[o + c] * mu[o + c];
  }
  precise float darkest = pc.shadow_tau * den;
  if (!(den > 0.0 && num <= den && num >= darkest)) return false;
  precise float dist = 0.0;
  for (uint c = 0u; c < C; ++c) {
    precise float e = num * mu[o + c] - den * x[c];
    dist = dist + e * e;
  }
  precise float bound = ((pc.match2 * var) * num) * num;
  return dist < bound;
}

// reference::gmm_pixel. The loops have constant trip counts (K, C are specialisation constants) and
// no early exits, so that drivers unroll them and every array index is a constant: the reference's
// `break`s become flags that stop the same steps.
// Returns the mask byte (reference::background_pixel): 0, 255, or pc.shadow_label for a shadow.
uint gmm_pixel(uint i, const uint n) {
  precise float x[3];
  for (uint c = 0u; c < C; ++c) x[c] = float(frame_byte(i * C + c));
  precise float w[AQV_GMM_MAX_COMPONENTS], v[AQV_GMM_MAX_COMPONENTS];
  precise float mu[AQV_GMM_MAX_COMPONENTS * 3];
  precise float d2[AQV_GMM_MAX_COMPONENTS];
  for (uint j = 0u; j < K; ++j) {
    w[j] = weight[j * n + i];
    v[j] = variance[j * n + i];
    for (uint c = 0u; c < C; ++c) mu[j * C + c] = mean[(j * C + c) * n + i];
  }
  // 1. The first used component, in sorted order, within match2 * var.
  int hit = -1;
  for (uint j = 0u; j < K; ++j) {
    d2[j] = 0.0;
    for (uint c = 0u; c < C; ++c) {
      precise float diff = x[c] - mu[j * C + c];
      d2[j] = d2[j] + diff * diff;
    }
    if (hit < 0 && w[j] > 0.0 && d2[j] < pc.match2 * v[j]) hit = int(j);
  }
  if (pc.alpha > 0.0) {
    // 2. Learning: weights, then the hit's mean and variance or a new component, then the sort.
    for (uint j = 0u; j < K; ++j) {
      if (!(w[j] > 0.0)) continue;
      if (int(j) == hit) w[j] = w[j] + pc.alpha * (1.0 - w[j]);
      else w[j] = w[j] - pc.alpha * w[j];
      if (w[j] < AQV_GMM_MIN_WEIGHT) w[j] = 0.0;
    }
    if (hit >= 0) {
      for (uint j = 0u; j < K; ++j) {
        if (int(j) != hit) continue;
        // The reference's second distance loop repeats the first one's operations: d2[j] is its value.
        for (uint c = 0u; c < C; ++c) {
          precise float diff = x[c] - mu[j * C + c];
          precise float m = mu[j * C + c] + pc.alpha * diff;
          mu[j * C + c] = m < AQV_BG_MIN_MEAN ? 0.0 : m;
        }
        precise float nv = v[j] + pc.alpha * (d2[j] - v[j]);
        v[j] = nv > pc.var_min ? nv : pc.var_min;
      }
    } else {
      hit = int(K) - 1;
      w[K - 1u] = pc.weight0;
      v[K - 1u] = pc.var0;
      for (uint c = 0u; c < C; ++c) mu[(K - 1u) * C + c] = x[c];
    }
    // Stable insertion sort by fitness, descending: component ii moves before ii-1 while
    // w_ii^2 var_(ii-1) > w_(ii-1)^2 var_ii; `moving` is the reference's inner-loop break.
    for (uint j = 1u; j < K; ++j) {
      bool moving = true;
      for (uint ii = j; ii > 0u; --ii) {
        precise float a = w[ii] * w[ii] * v[ii - 1u];
        precise float b = w[ii - 1u] * w[ii - 1u] * v[ii];
        moving = moving && a > b;
        if (moving) {
          const float tw = w[ii];
          w[ii] = w[ii - 1u];
          w[ii - 1u] = tw;
          const float tv = v[ii];
          v[ii] = v[ii - 1u];
          v[ii - 1u] = tv;
          for (uint c = 0u; c < C; ++c) {
            const float tm = mu[ii * C + c];
            mu[ii * C + c] = mu[(ii - 1u) * C + c];
            mu[(ii - 1u) * C + c] = tm;
          }
          if (hit == int(ii)) hit = int(ii) - 1;
          else if (hit == int(ii) - 1) hit = int(ii);
        }
      }
    }
    for (uint j = 0u; j < K; ++j) {
      weight[j * n + i] = w[j];
      variance[j * n + i] = v[j];
      for (uint c = 0u; c < C; ++c) mean[(j * C + c) * n + i] = mu[j * C + c];
    }
  }
  // 3. Background iff the weights sorted before the pixel's component sum to <= ratio * total.
  precise float total = 0.0, before = 0.0;
  for (uint j = 0u; j < K; ++j) {
    if (int(j) == hit) before = total;
    total = total + w[j];
  }
  precise float limit = pc.ratio * total;
  if (hit >= 0 && !(before > limit)) return 0u;
  // 4. Shadows (reference::gmm_shadow), on the updated model: the background components are j while
  // the weights sorted before j are <= ratio * total; `open` is the reference's early return.
  if (SHADOWS != 0u) {
    precise float sum = 0.0;
    bool open = true, shadow = false;
    for (uint j = 0u; j < K; ++j) {
      open = open && !(sum > limit);
      if (open && !shadow && shadow_of(x, mu, j * C, v[j])) shadow = true;
      sum = sum + w[j];
    }
    if (shadow) return pc.shadow_label;
  }
  return 255u;
}

// reference::gbm_pixel (component 0 only), then reference::gbm_shadow; returns the mask byte.
uint gbm_pixel(uint i, const uint n) {
  precise float x[3];
  for (uint c = 0u; c < C; ++c) x[c] = float(frame_byte(i * C + c));
  if (!(weight[i] > 0.0)) {  // the first frame this pixel sees is its background
    if (pc.alpha > 0.0) {
      weight[i] = 1.0;
      variance[i] = pc.var0;
      for (uint c = 0u; c < C; ++c) mean[c * n + i] = x[c];
    }
    return 0u;
  }
  precise float mu[AQV_GMM_MAX_COMPONENTS * 3];
  for (uint c = 0u; c < C; ++c) mu[c] = mean[c * n + i];
  precise float v = variance[i];
  precise float d2 = 0.0;
  for (uint c = 0u; c < C; ++c) {
    precise float diff = x[c] - mu[c];
    d2 = d2 + diff * diff;
  }
  const bool foreground = !(d2 < pc.match2 * v);
  if (pc.alpha > 0.0) {
    precise float rate = foreground ? pc.alpha * pc.foreground_factor : pc.alpha;
    for (uint c = 0u; c < C; ++c) {
      precise float m = mu[c] + rate * (x[c] - mu[c]);
      mu[c] = m < AQV_BG_MIN_MEAN ? 0.0 : m;
      mean[c * n + i] = mu[c];
    }
    precise float nv = v + rate * (d2 - v);
    v = nv > pc.var_min ? nv : pc.var_min;
    variance[i] = v;
  }
  if (!foreground) return 0u;
  if (SHADOWS != 0u && shadow_of(x, mu, 0u, v)) return pc.shadow_label;
  return 255u;
}

void main() {
  const uint i = item_index();
  const uint lane = gl_LocalInvocationID.x;
  uint byte_value = 0u;
  if (i < pc.items) {
    byte_value = METHOD == uint(AQV_BG_METHOD_GMM) ? gmm_pixel(i, pc.pixels) : gbm_pixel(i, pc.pixels);
  }
  // Every invocation reaches the barrier (no early return); pixels past the end give 0 bytes, which
  // pad the last word.
  mask_bytes[lane] = byte_value;
  barrier();
  if ((lane & 3u) == 0u && i < pc.items)
    mask_words[i >> 2] = mask_bytes[lane] | (mask_bytes[lane + 1u] << 8) | (mask_bytes[lane + 2u] << 16) |
                         (mask_bytes[lane + 3u] << 24);
}
