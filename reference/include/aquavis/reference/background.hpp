// Background-model reference: the specification of the GMM and GBM kernels.
//
// GMM (KaewTraKulPong & Bowden 2001, Algorithm 1 of the amphibious-robot paper), per pixel, K components
// kept sorted by fitness w/sigma (descending):
//   1. hit = the first used component (w > 0), in sorted order, with  sum_c (x_c - mu_c)^2 < d^2 var;
//   2. learning (alpha > 0): every used weight  w = w + alpha (1 - w)  for the hit,  w = w - alpha w  for
//      the others; a weight below AQV_GMM_MIN_WEIGHT becomes 0 (free);
//      the hit: mu_c = mu_c + alpha (x_c - mu_c) (below AQV_BG_MIN_MEAN: 0),  var = max(var + alpha (sum_c diff_c^2 - var), var_min);
//      no hit: the last component (the least probable, or a free one) becomes mu = x, var = var0, w = w0;
//      then a stable insertion sort by fitness, compared without sqrt or division: a before b iff
//      w_a^2 var_b > w_b^2 var_a (free components have w = 0 and var > 0, so they always sort last);
//   3. background iff the pixel's component comes before the background boundary B: the sum of the
//      weights sorted before it is <= T * (sum of all weights). Weights are never renormalised (that would
//      divide); comparing against T * total is the same test and keeps every backend bit-exact.
// var is the variance summed over the C channels (var0 = C sigma0^2, var_min = C sigma_min^2).
// GBM (one Gaussian): matched pixels learn at alpha, the others at alpha * foreground_rate_factor.
// Shadows (when on; MOG2's detectShadowGMM, Prati et al. 2003): a foreground pixel is a shadow when, for one
// of the background components j of the model *after* this frame's update (in sorted order, j = 0, 1, ...
// while the weights sorted before j are <= T * total, the components the background test counts; GBM:
// its one component), the brightness ratio a = x.mu / mu.mu is in [tau, 1] and the colour distortion
// |a mu - x|^2 < d^2 var a^2. Without division (num = x.mu, den = mu.mu): den > 0, num <= den,
// num >= tau den and  sum_c (num mu_c - den x_c)^2 < d^2 var num^2  (both sides times den^2). Its mask
// byte is shadow_label (0 or 127) instead of 255; the model's state does not depend on it.
// alpha_n = 1 / min(n, history) for the n-th frame (1-based) unless a learning rate is given; 0 freezes.
// Only correctly rounded add, subtract, multiply and comparisons: every backend matches exactly.
#pragma once
#include <cstdint>
#include <vector>

#include "aquavis/background_params.hpp"
#include "aquavis/image.hpp"
#include "background_constants.h"

namespace aquavis::reference {

// Per-frame constants, computed on the host (in double, rounded once).
struct BackgroundConstants {
  int method = AQV_BG_METHOD_GMM;
  int components = 4;  // 1 for GBM
  int channels = 1;
  float alpha = 0;      // this frame's learning rate
  float match2 = 6.25f; // d^2
  float ratio = 0.7f;   // T
  float var0 = 0, var_min = 0, weight0 = 0.05f, foreground_factor = 0.1f;
  bool shadows = false;     // re-label foreground shadows (BackgroundParams::shadows)
  float shadow_tau = 0.5f;  // tau
  int shadow_label = 0;     // 0 or 127
};
BackgroundConstants background_constants(const BackgroundParams& params, int channels, long long frame_number);

// The model of one image size, in planes: weight [k][i], variance [k][i], mean [k][c][i] (i = y*w + x).
// GBM uses k = 0 only; its weight plane is 1 once the pixel has seen a frame.
struct BackgroundState {
  int width = 0, height = 0, channels = 1, components = 1;
  long long frames = 0;  // frames learned so far
  std::vector<float> weight, variance, mean;
  std::size_t pixels() const { return std::size_t(width) * std::size_t(height); }
};
BackgroundState make_background_state(const BackgroundParams& params, const ImageDesc& frame);
// Gives `state` the shape of a model (fields set, planes resized to fit), for a backend reading its planes.
void shape_background_state(BackgroundState& state, const ImageDesc& frame, int components, long long frames);
// Throws Error(invalid_argument) naming every field or plane size of `given` that does not fit the model.
void check_background_state_fits(const BackgroundState& given, const ImageDesc& frame, int components);

// One pixel (inline, in background_pixel.hpp, so that the CPU path runs the very same code).

}  // namespace aquavis::reference

#include "aquavis/reference/background_pixel.hpp"

namespace aquavis::reference {

// Updates the model with a frame (8-bit, state.channels channels) and writes the mask (255 = foreground,
// 0 = background, shadow_label = a shadow when shadows are on).
void background_update(const BackgroundParams& params, BackgroundState& state, ConstImageView frame, ImageView mask);

}  // namespace aquavis::reference
