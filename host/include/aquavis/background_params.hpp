// Parameters of the per-pixel background models (moving-target detection).
#pragma once

namespace aquavis {

enum class BackgroundMethod {
  gmm,  // adaptive Gaussian mixture, KaewTraKulPong & Bowden 2001 (the spherical robot's detector)
  gbm,  // one Gaussian per pixel (the earlier prototype's detector)
};

struct BackgroundParams {
  BackgroundMethod method = BackgroundMethod::gmm;
  int components = 4;             // K, 3..5 (GMM only)
  float match_sigmas = 2.5f;      // d: a pixel matches a component within d standard deviations
  // T: the background is the first B components whose weights pass T. Measured on CDnet highway (colour,
  // 3x3 opening, frames 470-1100): F = 0.80 at T = 0.7, 0.88 at 0.6, 0.90 at 0.5; 0.6 keeps room for the
  // multi-modal backgrounds (swaying plants) that the robot meets.
  float background_ratio = 0.6f;
  int history = 200;              // warm start: alpha_n = 1 / min(n, history)
  float learning_rate = -1.0f;    // < 0: the warm-start rule above; 0: frozen model; > 0: fixed alpha
  float initial_sigma = 15.0f;    // sigma_0 of a new component (grey levels)
  // Variance floor, as a standard deviation: below ~5 grey levels JPEG and sensor noise read as motion
  // (highway F: 0.80 at 3, 0.84 at 4-5 with T = 0.7).
  float min_sigma = 5.0f;
  float initial_weight = 0.05f;   // weight of a component that replaces the least probable one
  float foreground_rate_factor = 0.1f;  // GBM: foreground pixels learn at alpha * this (absorbs slow changes)
  // Shadows (MOG2's test, Prati et al.): a foreground pixel that is a darker copy of one of the model's
  // background components -- brightness ratio a = x.mu / mu.mu in [shadow_tau, 1] and colour distortion
  // |a mu - x|^2 < d^2 var a^2 -- is written as shadow_label instead of 255. Off until tuned.
  bool shadows = false;
  float shadow_tau = 0.5f;  // tau: the darkest shadow, as a share of the background's brightness, (0, 1)
  int shadow_label = 0;     // the mask value of a shadow pixel: 0 (background) or 127 (OpenCV's shadow value)

  bool operator==(const BackgroundParams&) const = default;
};

// Throws Error(invalid_argument) naming the offending parameter.
void validate(const BackgroundParams& params);

}  // namespace aquavis
