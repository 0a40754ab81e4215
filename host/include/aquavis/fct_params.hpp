// Parameters of the Fast Compressive Tracker (Zhang, Zhang & Yang, TPAMI 2014) and its Kalman prediction.
#pragma once
#include <cstdint>

namespace aquavis {

enum class KalmanModel {
  off,                    // search around the last position (plain FCT)
  constant_velocity,      // 4 states (x, y, vx, vy): the earlier prototype
  constant_acceleration,  // 6 states (x, y, vx, vy, ax, ay): equation 10 of the amphibious-robot paper
  interacting,            // constant velocity mixed with holding still (interacting multiple models, IMM);
                          // the still model's random step has the measurement's variance r
};

struct FctParams {
  int features = 100;          // m: random Haar-like features (sparse measurement matrix rows)
  int min_rects = 2;           // rectangles per feature, drawn in [min_rects, max_rects]
  int max_rects = 4;
  std::uint32_t seed = 1;      // of the measurement matrix and of the negative sampling
  int positive_radius = 4;     // training positives: offsets (px) with |o| < this
  int negative_inner = 8;      // training negatives: inner <= |o| < outer, at most max_negatives of them
  int negative_outer = 30;
  int max_negatives = 100;
  double learning_rate = 0.85; // lambda: weight of the old classifier in each update
  int coarse_radius = 25;      // detection: coarse search |o| < radius at step...
  int coarse_step = 4;
  int fine_radius = 10;        // ...then fine around the coarse best
  int fine_step = 1;
  double min_sigma = 1.0;      // guard: a feature's standard deviation is at least this (feature units)

  // Motion prediction. Mean success AUC, FCT seeds 1-5 (eval track; docs/benchmarks.md "Motion prediction"):
  //   5 OTB/VOT sequences of shared/data: off 0.451, cv q=0.01 0.413, imm q=3 0.452 -- no predictor beats
  //   the last position there: even with the true positions, extrapolating the velocity misses by as
  //   much as not moving does (their motion is jitter at 30 fps);
  //   12 synthetic-scene sequences (`aquavis scene`, smooth motion), every frame / every 2nd / every 4th:
  //   off 0.425 / 0.303 / 0.125, cv q=10 0.442 / 0.539 / 0.348, imm q=3 0.373 / 0.426 / 0.339.
  // imm follows steady motion and falls back to the last position when the motion is erratic. Single
  // runs vary by +-0.1 with the seed; as the mean of many seeds (eval track --seeds), imm minus off, every
  // frame / every 2nd: shared +0.001 / -0.020, figure-of-eight +0.018 / +0.130, burst-and-glide fish
  // (scene --path wander) -0.000 / -0.034 (docs/benchmarks.md, "Over many seeds").
  // Issue 15: chosen on the tuning set of the fixed split alone (docs/benchmarks.md, "FCT's motion model"),
  // mean of seeds 1-10: off 0.379, imm 0.379 (+0.001), imm with the innovation gate 0.379 (+0.001), cv
  // 0.370, ca 0.276. No model beats the last position by more than the seed noise (+0.005), so off is the
  // default; imm stays the choice at a low frame rate (figure-of-eight at every 2nd frame: +0.052).
  KalmanModel kalman = KalmanModel::off;
  double process_noise = 3.0;      // q: spectral density of the white acceleration (jerk for CA), px^2/frame^k
  double measurement_noise = 25.0; // r: variance of a measured position, px^2 (FCT's jitter is a few px)
  // imm: the still model's step variance follows the measured steps (KalmanPredictor; 0: fixed at r).
  // Imm minus off, mean AUC of seeds 1-10, at every frame / 2nd / 4th, with 0.1 (with 0):
  //   shared +0.001 / -0.004 / -0.016 (+0.001 / -0.020 / -0.044),
  //   figure-of-eight +0.008 / +0.052 / +0.054 (+0.018 / +0.130 / +0.127, seeds 1-20),
  //   wander +0.005 / -0.010 / -0.004 (-0.000 / -0.034 / -0.015).
  // 0.1 is level or above at every frame on all three sets and loses less on real targets at a low frame
  // rate; it gives up part of the gain on smooth motion. Siam, shared: 0.504 with 0.1, 0.489 with 0.
  double still_step_rate = 0.1;
  // Search at the prediction only while the moving model's normalised innovations are small (KalmanPredictor's
  // innovation_gate; 0: always). FCT only.
  double innovation_gate = 0.0;
  // Tracker state. The confidence of a frame is its best naive-Bayes score divided by the typical score of
  // the tracked frames so far (an exponential mean, weight confidence_memory for the newest): about 1
  // while the target looks as it did. Below min_confidence the frame is PREDICTED (the box coasts on the
  // prediction and the classifier does not learn); after max_predicted such frames in a row the target
  // is LOST. The search goes on around the last position, and a confident frame tracks again.
  // 0: a frame is PREDICTED when its best candidate looks more like background than target (H < 0).
  // Measured: 0 gave AUC 0.505 without prediction, 0.2-0.5 gave 0.41-0.42 (occlusions made the box coast away).
  double min_confidence = 0.0;
  double confidence_memory = 0.1;
  int max_predicted = 10;

  bool operator==(const FctParams&) const = default;
};

// Throws Error(invalid_argument) naming the offending parameter.
void validate(const FctParams& params);

}  // namespace aquavis
