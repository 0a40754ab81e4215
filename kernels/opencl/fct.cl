/* One frame of the Fast Compressive Tracker on OpenCL C 1.2: reference::fct::run_frame
 * (reference/fct.cpp), operation for operation, so that integral image, features, scores and the chosen
 * positions are the reference's. Built by host/src/opencl/cl_fct.cpp with -cl-std=CL1.2 and:
 *   AQV_FCT_CHANNELS  1 (grey) or 3 (B,G,R) bytes per frame pixel
 *   AQV_VEC           adjacent integral-image columns per work-item of fct_integral_cols (1, 2, 4, 8, 16)
 * The host builds without -cl-fast-relaxed-math and -cl-mad-enable and contraction is off below: the
 * scores are correctly rounded float add, sub and mul in the reference's order.
 *
 * Kernels, in the order the host records them:
 *   fct_integral_rows     one work-item per frame row: grey levels and their running row sums into
 *                         integral row y + 1 (column 0 set to 0). CPU devices.
 *   fct_integral_rows_wg  the same with a work-group per row: chunks of local-size pixels, each a local
 *                         scan plus the carry of the chunks before it. GPUs.
 *   fct_integral_cols     running column sums, row 0 set to 0: the (w+1) x (h+1) uint integral image.
 *   fct_score             one work-item per candidate: its m features and score. CPU devices.
 *   fct_score_wg          a work-group per candidate: each work-item the terms of features lid, lid + n,
 *                         ...; work-item 0 adds them up in feature order. GPUs.
 *   fct_argmax            one work-group: the first maximum in offset order among the candidates whose box
 *                         fits (scores staged through local memory, scanned by work-item 0).
 *   fct_features          the training features: work-item (g, s) writes features [g * per_item,
 *                         (g + 1) * per_item) of sample s (positives first, then negatives) and, for g = 0,
 *                         the sample's valid flag; a sample whose box leaves the frame gets zeros.
 *
 * Everything the host reads back is in one int buffer, `results` (word offsets are kernel arguments):
 * per search a record of 3 words (x, y, score bits) at `out_word`, the candidates' score bits, the valid
 * flags and the features of the training samples. Positions a kernel starts from are either arguments
 * (base_word < 0) or a record an earlier kernel wrote (results[base_word], results[base_word + 1]): the
 * fine search and the training features follow the device's argmax with no host round trip. */
#pragma OPENCL FP_CONTRACT OFF

#include "fct_constants.h"

#ifndef AQV_FCT_CHANNELS
#define AQV_FCT_CHANNELS 1
#endif
#ifndef AQV_VEC
#define AQV_VEC 1
#endif
#if AQV_FCT_CHANNELS != 1 && AQV_FCT_CHANNELS != 3
#error "AQV_FCT_CHANNELS must be 1 or 3"
#endif

/* Local-memory arrays of the work-group kernels: their largest work-group. */
#define AQV_FCT_CHUNK 256

#define AQV_CAT_(a, b) a##b
#define AQV_CAT(a, b) AQV_CAT_(a, b)
#if AQV_VEC == 2 || AQV_VEC == 4 || AQV_VEC == 8 || AQV_VEC == 16
typedef AQV_CAT(uint, AQV_VEC) uintv;
#define AQV_VLOAD(p) AQV_CAT(vload, AQV_VEC)(0, (p))
#define AQV_VSTORE(v, p) AQV_CAT(vstore, AQV_VEC)((v), 0, (p))
#elif AQV_VEC != 1
#error "AQV_VEC must be 1, 2, 4, 8 or 16"
#endif

/* ---------------------------------------------------------------------------------------------------- */
/* Integral image                                                                                       */

inline uint grey_at(global const uchar* row, uint x) {
#if AQV_FCT_CHANNELS == 1
  return (uint)row[x];
#else
  global const uchar* p = row + 3u * x;
  return (29u * (uint)p[0] + 150u * (uint)p[1] + 77u * (uint)p[2] + 128u) >> 8;
#endif
}

kernel void fct_integral_rows(global const uchar* frame, global uint* ii, uint w, uint h) {
  const uint y = (uint)get_global_id(0);
  if (y >= h) return;
  global const uchar* row = frame + (size_t)y * w * AQV_FCT_CHANNELS;
  global uint* out = ii + (size_t)(y + 1u) * (w + 1u);
  out[0] = 0u;
  uint line = 0u;
  for (uint x = 0; x < w; ++x) {
    line += grey_at(row, x);
    out[x + 1u] = line;
  }
}

/* A work-group per row (global = h x local size, at most AQV_FCT_CHUNK). */
kernel void fct_integral_rows_wg(global const uchar* frame, global uint* ii, uint w, uint h) {
  local uint buf[AQV_FCT_CHUNK];
  const uint y = (uint)get_group_id(0), lid = (uint)get_local_id(0), n = (uint)get_local_size(0);
  if (y >= h) return;  /* uniform in the work-group */
  global const uchar* row = frame + (size_t)y * w * AQV_FCT_CHANNELS;
  global uint* out = ii + (size_t)(y + 1u) * (w + 1u);
  if (lid == 0) out[0] = 0u;
  uint carry = 0u;
  for (uint x0 = 0; x0 < w; x0 += n) {
    const uint x = x0 + lid;
    buf[lid] = x < w ? grey_at(row, x) : 0u;
    barrier(CLK_LOCAL_MEM_FENCE);
    for (uint off = 1; off < n; off <<= 1) {  /* inclusive Hillis-Steele scan; sums are exact mod 2^32 */
      const uint t = lid >= off ? buf[lid - off] : 0u;
      barrier(CLK_LOCAL_MEM_FENCE);
      buf[lid] += t;
      barrier(CLK_LOCAL_MEM_FENCE);
    }
    if (x < w) out[x + 1u] = carry + buf[lid];
    carry += buf[n - 1u];
    barrier(CLK_LOCAL_MEM_FENCE);
  }
}

/* Work-item x: columns [x * AQV_VEC, x * AQV_VEC + AQV_VEC) of the w + 1. */
kernel void fct_integral_cols(global uint* ii, uint w, uint h) {
  const uint stride = w + 1u;
  const uint x0 = (uint)get_global_id(0) * AQV_VEC;
  if (x0 >= stride) return;
#if AQV_VEC > 1
  if (x0 + AQV_VEC <= stride) {
    uintv acc = (uintv)(0u);
    AQV_VSTORE(acc, ii + x0);
    for (uint y = 1; y <= h; ++y) {
      global uint* p = ii + (size_t)y * stride + x0;
      acc += AQV_VLOAD(p);
      AQV_VSTORE(acc, p);
    }
    return;
  }
#endif
  const uint x1 = min(x0 + (uint)AQV_VEC, stride);
  for (uint x = x0; x < x1; ++x) {
    uint acc = 0u;
    ii[x] = 0u;
    for (uint y = 1; y <= h; ++y) {
      const size_t i = (size_t)y * stride + x;
      acc += ii[i];
      ii[i] = acc;
    }
  }
}

/* ---------------------------------------------------------------------------------------------------- */
/* Features and scores                                                                                  */

/* reference::fct::fits */
inline int box_fits(int x, int y, int box_w, int box_h, int frame_w, int frame_h) {
  return x >= 0 && y >= 0 && x + box_w <= frame_w && y + box_h <= frame_h;
}

/* reference::fct::feature_value: the four-corner sum of each rectangle (exact modulo 2^32), times its
 * weight, summed as int in rectangle order. The host checked every rectangle lies inside the box. */
inline int feature_value(global const uint* ii, uint stride, global const int* feature, int px, int py) {
  int value = 0;
  const int rects = feature[0];
  for (int r = 0; r < rects; ++r) {
    global const int* rect = feature + 1 + 5 * r;
    const uint x0 = (uint)(px + rect[0]), y0 = (uint)(py + rect[1]);
    const uint x1 = x0 + (uint)rect[2], y1 = y0 + (uint)rect[3];
    const uint sum = ii[y1 * stride + x1] - ii[y0 * stride + x1] - ii[y1 * stride + x0] + ii[y0 * stride + x0];
    value += rect[4] * (int)sum;
  }
  return value;
}

/* One feature's term of reference::fct::score: k_neg (v - mu_neg)^2 - k_pos (v - mu_pos)^2. */
inline float feature_term(global const float* t, int value) {
  const float v = (float)value;
  const float dp = v - t[0], dn = v - t[2];
  return t[3] * (dn * dn) - t[1] * (dp * dp);
}

/* Candidate o of a search is base + offsets[first + o]; its score bits go to results[scores_word + o]. */
#define AQV_FCT_SCORE_PARAMS                                                                                   \
  global const uint *ii, uint stride, global const int *bank, uint features, global const float *terms,        \
      float offset, int box_w, int box_h, int frame_w, int frame_h, global const int2 *offsets, uint first,    \
      uint count, int base_x, int base_y, int base_word, global int *results, uint scores_word

kernel void fct_score(AQV_FCT_SCORE_PARAMS) {
  const uint o = (uint)get_global_id(0);
  if (o >= count) return;
  const int bx = base_word >= 0 ? results[base_word] : base_x;
  const int by = base_word >= 0 ? results[base_word + 1] : base_y;
  const int2 d = offsets[first + o];
  const int px = bx + d.x, py = by + d.y;
  float score = AQV_FCT_INVALID_SCORE;
  if (box_fits(px, py, box_w, box_h, frame_w, frame_h)) {
    float h = 0.0f;
    for (uint f = 0; f < features; ++f)
      h = h + feature_term(terms + f * AQV_FCT_TERM_WORDS,
                           feature_value(ii, stride, bank + f * AQV_FCT_FEATURE_WORDS, px, py));
    score = h + offset;
  }
  results[scores_word + o] = as_int(score);
}

/* Work-group o (global = count x local size, at most AQV_FCT_CHUNK): candidate o. */
kernel void fct_score_wg(AQV_FCT_SCORE_PARAMS) {
  local float part[AQV_FCT_MAX_FEATURES];
  const uint o = (uint)get_group_id(0), lid = (uint)get_local_id(0), n = (uint)get_local_size(0);
  if (o >= count) return;  /* uniform in the work-group */
  const int bx = base_word >= 0 ? results[base_word] : base_x;
  const int by = base_word >= 0 ? results[base_word + 1] : base_y;
  const int2 d = offsets[first + o];
  const int px = bx + d.x, py = by + d.y;
  if (!box_fits(px, py, box_w, box_h, frame_w, frame_h)) {  /* uniform too */
    if (lid == 0) results[scores_word + o] = as_int(AQV_FCT_INVALID_SCORE);
    return;
  }
  for (uint f = lid; f < features; f += n)
    part[f] = feature_term(terms + f * AQV_FCT_TERM_WORDS, feature_value(ii, stride, bank + f * AQV_FCT_FEATURE_WORDS, px, py));
  barrier(CLK_LOCAL_MEM_FENCE);
  if (lid == 0) {
    float h = 0.0f;
    for (uint f = 0; f < features; ++f) h = h + part[f];
    results[scores_word + o] = as_int(h + offset);
  }
}

/* One work-group (any size up to AQV_FCT_CHUNK): reference best_of's argmax over the scores that
 * fct_score wrote, as the record (x, y, score bits) at results[out_word]. No candidate fits: the base and
 * AQV_FCT_INVALID_SCORE, as the reference. */
kernel void fct_argmax(global int* results, uint scores_word, global const int2* offsets, uint first, uint count,
                       int base_x, int base_y, int base_word, int box_w, int box_h, int frame_w, int frame_h,
                       uint out_word) {
  local float chunk[AQV_FCT_CHUNK];
  local int2 chunk_offsets[AQV_FCT_CHUNK];
  const uint lid = (uint)get_local_id(0), n = (uint)get_local_size(0);
  const int bx = base_word >= 0 ? results[base_word] : base_x;
  const int by = base_word >= 0 ? results[base_word + 1] : base_y;
  int best_x = bx, best_y = by, any = 0;
  float best = AQV_FCT_INVALID_SCORE;
  for (uint c0 = 0; c0 < count; c0 += AQV_FCT_CHUNK) {
    const uint len = min(count - c0, (uint)AQV_FCT_CHUNK);
    for (uint i = lid; i < len; i += n) {
      chunk[i] = as_float(results[scores_word + c0 + i]);
      chunk_offsets[i] = offsets[first + c0 + i];
    }
    barrier(CLK_LOCAL_MEM_FENCE);
    if (lid == 0) {
      for (uint i = 0; i < len; ++i) {
        const int px = bx + chunk_offsets[i].x, py = by + chunk_offsets[i].y;
        if (!box_fits(px, py, box_w, box_h, frame_w, frame_h)) continue;
        const float s = chunk[i];
        if (!any || s > best) {
          best_x = px;
          best_y = py;
          best = s;
          any = 1;
        }
      }
    }
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  if (lid == 0) {
    results[out_word] = best_x;
    results[out_word + 1u] = best_y;
    results[out_word + 2u] = as_int(best);
  }
}

/* Sample s < n_pos is at base + positives[first_pos + s], the others at base + negatives[s - n_pos]. */
kernel void fct_features(global const uint* ii, uint stride, global const int* bank, uint features, uint per_item,
                         int box_w, int box_h, int frame_w, int frame_h, global const int2* positives, uint first_pos,
                         uint n_pos, global const int2* negatives, uint n_neg, int base_x, int base_y, int base_word,
                         global int* results, uint valid_word, uint features_word) {
  const uint g = (uint)get_global_id(0), s = (uint)get_global_id(1);
  if (s >= n_pos + n_neg) return;
  const uint f0 = g * per_item;
  if (f0 >= features) return;
  const uint f1 = min(f0 + per_item, features);
  const int bx = base_word >= 0 ? results[base_word] : base_x;
  const int by = base_word >= 0 ? results[base_word + 1] : base_y;
  const int2 d = s < n_pos ? positives[first_pos + s] : negatives[s - n_pos];
  const int px = bx + d.x, py = by + d.y;
  const int ok = box_fits(px, py, box_w, box_h, frame_w, frame_h);
  if (g == 0) results[valid_word + s] = ok ? 1 : 0;
  global int* out = results + features_word + (size_t)s * features;
  for (uint f = f0; f < f1; ++f) out[f] = ok ? feature_value(ii, stride, bank + f * AQV_FCT_FEATURE_WORDS, px, py) : 0;
}
