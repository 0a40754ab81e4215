// FCT steps 2-4: the per-sample work of one frame, equal to reference::fct::run_frame. A sample is the
// target box (box_w x box_h) at base + offset; it is valid when the box lies inside the frame. The STEP
// constant picks the step (vk_fct.cpp: SampleStep):
//  0 score coarse: one invocation per coarse offset around the start position: the sample's m feature
//                  values and its naive-Bayes score, or AQV_FCT_INVALID_SCORE when it is not valid;
//  1 score fine:   the same for the fine offsets around the coarse best, read from the results header;
//  2 best coarse:  one invocation: the first maximum, in offset order, of the valid coarse samples'
//                  scores (the start position and AQV_FCT_INVALID_SCORE when none is valid), written to
//                  the header as the coarse best and its score;
//  3 best fine:    the same over the fine samples around the coarse best: the final best and its score;
//  4 features:     one invocation per (training offset, feature): the feature's value at the final best
//                  (or at the start position when the frame is not searched), 0 when the sample is not
//                  valid; the feature-0 invocation also writes the sample's valid flag.
// Features are int32 sums of 4-corner uint32 rectangle sums times +1/-1 weights, in rectangle order
// (wrap-around arithmetic: the reference's words). Scores are the reference's float operations in the
// reference's order, every intermediate `precise` (no contraction into FMA), so they are its bits.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "fct_abi.h"
#include "fct_constants.h"

layout(local_size_x_id = AQV_FCT_SPEC_LOCAL_SIZE) in;
layout(constant_id = AQV_FCT_SPEC_STEP) const uint STEP = AQV_FCT_SAMPLES_SCORE_COARSE;  // AQV_FCT_SAMPLES_*

layout(push_constant) uniform Push { AQV_FCT_PUSH(AQV_GLSL_PUSH_MEMBER) } pc;

// Written once at creation: the feature bank (m x AQV_FCT_FEATURE_WORDS), the coarse and fine offsets.
layout(std430, binding = AQV_FCT_BINDING_STATIC) readonly buffer Static { int static_words[]; };
layout(std430, binding = AQV_FCT_BINDING_INTEGRAL) readonly buffer Integral { uint ii[]; };  // [(h+1)][(w+1)]
// Uploaded per frame: the classifier terms (m x AQV_FCT_TERM_WORDS floats), positive and negative offsets.
layout(std430, binding = AQV_FCT_BINDING_INPUTS) readonly buffer Inputs { uint input_words[]; };
// Header (AQV_FCT_HEADER_* words), the coarse and fine scores, the training valid flags and feature values.
layout(std430, binding = AQV_FCT_BINDING_RESULTS) buffer Results { uint results[]; };

const uint HEADER_COARSE_X = uint(AQV_FCT_HEADER_COARSE_X), HEADER_COARSE_Y = uint(AQV_FCT_HEADER_COARSE_Y);
const uint HEADER_BEST_X = uint(AQV_FCT_HEADER_BEST_X), HEADER_BEST_Y = uint(AQV_FCT_HEADER_BEST_Y);
const uint HEADER_COARSE_SCORE = uint(AQV_FCT_HEADER_COARSE_SCORE), HEADER_SCORE = uint(AQV_FCT_HEADER_SCORE);

uint item_index() {
  return (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
}

bool fits(ivec2 p) {
  return p.x >= 0 && p.y >= 0 && p.x + pc.box_w <= int(pc.width) && p.y + pc.box_h <= int(pc.height);
}

// reference::fct::feature_value of feature f at p (a valid sample).
int feature_value(uint f, ivec2 p) {
  const uint stride = pc.width + 1u;
  const uint word = f * uint(AQV_FCT_FEATURE_WORDS);
  const int rects = min(static_words[word], AQV_FCT_MAX_RECTS);
  int value = 0;
  for (int r = 0; r < rects; ++r) {
    const uint at = word + 1u + 5u * uint(r);
    const uint x0 = uint(p.x + static_words[at]), y0 = uint(p.y + static_words[at + 1u]);
    const uint x1 = x0 + uint(static_words[at + 2u]), y1 = y0 + uint(static_words[at + 3u]);
    const uint sum = ii[y1 * stride + x1] - ii[y0 * stride + x1] - ii[y1 * stride + x0] + ii[y0 * stride + x0];
    value += static_words[at + 4u] * int(sum);
  }
  return value;
}

// reference::fct::score over the sample's features, computed as they are needed.
float score(ivec2 p) {
  precise float h = 0.0;
  for (uint f = 0u; f < pc.features; ++f) {
    const uint t = f * uint(AQV_FCT_TERM_WORDS);
    const float mu_pos = uintBitsToFloat(input_words[t]), k_pos = uintBitsToFloat(input_words[t + 1u]);
    const float mu_neg = uintBitsToFloat(input_words[t + 2u]), k_neg = uintBitsToFloat(input_words[t + 3u]);
    precise float v = float(feature_value(f, p));
    precise float dp = v - mu_pos;
    precise float dn = v - mu_neg;
    precise float term = k_neg * (dn * dn) - k_pos * (dp * dp);
    h = h + term;
  }
  precise float result = h + pc.score_offset;
  return result;
}

ivec2 header_position(uint x_word) { return ivec2(int(results[x_word]), int(results[x_word + 1u])); }

ivec2 static_offset(uint o) {
  const uint at = pc.list_offset + 2u * o;
  return ivec2(static_words[at], static_words[at + 1u]);
}

void main() {
  const uint i = item_index();
  if (i >= pc.items) return;
  const ivec2 start = ivec2(pc.start_x, pc.start_y);
  if (STEP == uint(AQV_FCT_SAMPLES_SCORE_COARSE) || STEP == uint(AQV_FCT_SAMPLES_SCORE_FINE)) {
    const ivec2 base = STEP == uint(AQV_FCT_SAMPLES_SCORE_COARSE) ? start : header_position(HEADER_COARSE_X);
    const ivec2 p = base + static_offset(i);
    const float s = fits(p) ? score(p) : AQV_FCT_INVALID_SCORE;
    results[pc.scores_offset + i] = floatBitsToUint(s);
  } else if (STEP == uint(AQV_FCT_SAMPLES_BEST_COARSE) || STEP == uint(AQV_FCT_SAMPLES_BEST_FINE)) {
    // best_of: `if (!any || scores[o] > best_score)` over the valid samples, in offset order.
    const ivec2 base = STEP == uint(AQV_FCT_SAMPLES_BEST_COARSE) ? start : header_position(HEADER_COARSE_X);
    ivec2 best = base;
    float best_score = AQV_FCT_INVALID_SCORE;
    bool any = false;
    for (uint o = 0u; o < pc.count; ++o) {
      const ivec2 p = base + static_offset(o);
      if (!fits(p)) continue;
      const float s = uintBitsToFloat(results[pc.scores_offset + o]);
      if (!any || s > best_score) {
        best = p;
        best_score = s;
        any = true;
      }
    }
    const uint x_word = STEP == uint(AQV_FCT_SAMPLES_BEST_COARSE) ? HEADER_COARSE_X : HEADER_BEST_X;
    results[x_word] = uint(best.x);
    results[x_word + 1u] = uint(best.y);
    results[STEP == uint(AQV_FCT_SAMPLES_BEST_COARSE) ? HEADER_COARSE_SCORE : HEADER_SCORE] = floatBitsToUint(best_score);
  } else {
    const uint o = i / pc.features, f = i - o * pc.features;
    const ivec2 base = pc.base_from_best != 0u ? header_position(HEADER_BEST_X) : start;
    const uint at = pc.list_offset + 2u * o;
    const ivec2 p = base + ivec2(int(input_words[at]), int(input_words[at + 1u]));
    const bool valid = fits(p);
    results[pc.values_offset + i] = valid ? uint(feature_value(f, p)) : 0u;
    if (f == 0u) results[pc.valid_offset + o] = valid ? 1u : 0u;
  }
}
