// Parameters of the per-pixel background models (moving-target detection).
#pragma once

namespace aquavis {

enum class BackgroundMethod {
  gmm,  // adaptive Gaussian mixture, KaewTraKulPong & Bowden 2001 (the spherical robot's detector)
  gbm,  // one Gaussian per pixel (the earlier prototype's detector)
};

struct BackgroundParams {
  BackgroundMethod method = BackgroundMethod::gmm;
  // The defaults below were chosen on the tuning split of shared/data/detection (issue 16; the search is
  // bench/detection-tuning.py, the numbers docs/benchmarks.md "Detection: tuning and validation"): CDnet's
  // category-mean F there 0.482 -> 0.569 (validation 0.524 -> 0.545), with CDnet highway held at F >= 0.93.
  // The numbers in the comments are that search's tuning-split scores, the other keys at their defaults.
  int components = 3;             // K, 3..5 (GMM only); 4 and 5 took highway below the 0.93 floor
  float match_sigmas = 2.5f;      // d: a pixel matches a component within d standard deviations
  // T: the background is the first B components whose weights pass T. Tuning-split F (history 100): 0.562
  // at 0.3, 0.561 at 0.4, 0.552 at 0.6, 0.533 at 0.7 (the old default 0.6 was chosen on highway alone).
  float background_ratio = 0.3f;
  // Warm start: alpha_n = 1 / min(n, history). Short: the clips of the split have no warm-up frames, and
  // a fast model absorbs waves, glitter and camera shake (0.568 at 30, 0.563 at 50, 0.562 at 100, 0.561 at 200).
  int history = 30;
  float learning_rate = -1.0f;    // < 0: the warm-start rule above; 0: frozen model; > 0: fixed alpha
  float initial_sigma = 10.0f;    // sigma_0 of a new component (grey levels); 15 and 20 took highway below the floor
  // Variance floor, as a standard deviation (per channel: var_min = C sigma^2). JPEG and sensor noise, and
  // the water clips' ripples, read as motion below it: tuning-split F 0.502 at 4, 0.526 at 5, 0.542 at 8,
  // 0.562 at 10 (history 100). It may not exceed initial_sigma.
  float min_sigma = 10.0f;
  float initial_weight = 0.05f;   // weight of a component that replaces the least probable one
  float foreground_rate_factor = 0.1f;  // GBM: foreground pixels learn at alpha * this (absorbs slow changes)
  // Shadows (MOG2's test, Prati et al.): a foreground pixel that is a darker copy of one of the model's
  // background components -- brightness ratio a = x.mu / mu.mu in [shadow_tau, 1] and colour distortion
  // |a mu - x|^2 < d^2 var a^2 -- is written as shadow_label instead of 255. Off: on the tuning split it
  // cost F 0.569 -> 0.37 (grey clips: any darker pixel passes; on highway the dark cars do).
  bool shadows = false;
  float shadow_tau = 0.5f;  // tau: the darkest shadow, as a share of the background's brightness, (0, 1)
  int shadow_label = 0;     // the mask value of a shadow pixel: 0 (background) or 127 (OpenCV's shadow value)

  bool operator==(const BackgroundParams&) const = default;
};

// Throws Error(invalid_argument) naming the offending parameter.
void validate(const BackgroundParams& params);

}  // namespace aquavis
