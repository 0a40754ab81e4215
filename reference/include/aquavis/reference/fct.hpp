// Fast Compressive Tracker reference (Zhang, Zhang & Yang, "Fast Compressive Tracking", TPAMI 2014): the
// specification of the FCT kernels. What one frame's device work is, and the classifier around it.
//
// - Features: m random sparse Haar-like features, each 2-4 rectangles inside the target box with weights
//   +1/-1 (the rows of the sparse measurement matrix), drawn once from std::mt19937(seed). A feature's
//   value at a sample is the weighted sum of its rectangles' pixel sums: an exact int32.
// - Pixel sums come from a 32-bit unsigned integral image ((w+1) x (h+1), first row and column 0) of the
//   grey frame (colour: (29 B + 150 G + 77 R + 128) >> 8); sums wrap modulo 2^32, and every rectangle sum
//   is exact (a float integral image is wrong past 2^24, i.e. at 640x480).
// - Naive Bayes: per feature, Gaussians N(mu_pos, sigma_pos) and N(mu_neg, sigma_neg). The response of a
//   sample is the log-likelihood ratio H(v) = sum_i log p(v_i | target) - log p(v_i | background)
//     = sum_i [ log(sigma_neg/sigma_pos) + (v_i - mu_neg)^2 / (2 sigma_neg^2) - (v_i - mu_pos)^2 / (2 sigma_pos^2) ].
//   (Equations 12-14 of the amphibious-robot paper divide by mu_pos instead of sigma_pos and add 1e-30
//   guards; this is the correct Gaussian log-ratio, with sigma >= min_sigma as the guard.) The logarithms
//   are summed on the host into one offset; the kernels then add and multiply only, in feature order, so
//   every backend's scores are the reference's bits.
// - One frame's search: from a start position (the box's top-left, clamped into the image), coarse offsets
//   (|o| < 25 at step 4), the best (the first maximum in offset order), then fine offsets (|o| < 10,
//   step 1) around it; then the training features at the final position: positives (|o| < 4) and the
//   frame's negatives (8 <= |o| < 30, at most 100 chosen by the host). A sample whose box leaves the
//   image is invalid: score AQV_FCT_INVALID_SCORE, features 0 and flagged.
#pragma once
#include <cstdint>
#include <vector>

#include "aquavis/fct_params.hpp"
#include "aquavis/image.hpp"
#include "fct_constants.h"

namespace aquavis::reference::fct {

struct Offset {
  int dx = 0, dy = 0;
  bool operator==(const Offset&) const = default;
};
struct Position {
  int x = 0, y = 0;  // top-left corner of a sample box
  bool operator==(const Position&) const = default;
};

// The measurement matrix for a box_w x box_h target: features x AQV_FCT_FEATURE_WORDS int32 words.
struct FeatureBank {
  int box_w = 0, box_h = 0, count = 0;
  std::vector<std::int32_t> words;
  const std::int32_t* feature(int i) const { return words.data() + std::size_t(i) * AQV_FCT_FEATURE_WORDS; }
};
FeatureBank make_features(int box_w, int box_h, const FctParams& params);

// Offsets (dx, dy), multiples of `step`, with inner^2 <= dx^2 + dy^2 < outer^2, in raster order (dy, then dx).
std::vector<Offset> offsets_in_ring(int inner, int outer, int step = 1);

// The grey level the integral image sums: the pixel itself, or (29 B + 150 G + 77 R + 128) >> 8.
std::vector<std::uint32_t> integral_image(ConstImageView frame);

// The value of `feature` (AQV_FCT_FEATURE_WORDS words) at sample position p; ii has (w+1) columns.
std::int32_t feature_value(const std::uint32_t* ii, int ii_stride, const std::int32_t* feature, Position p);

// Per-feature classifier terms for the kernels (AQV_FCT_TERM_WORDS floats each) and the summed offset.
struct ScoreTerms {
  std::vector<float> words;
  float offset = 0;
};

struct Classifier {
  std::vector<double> mu_pos, sigma_pos, mu_neg, sigma_neg;
  bool trained = false;
  // values: n samples x m features, row-major. The first update takes the samples' statistics as they
  // are; later ones blend: mu = l mu + (1-l) mu', sigma = sqrt(l s^2 + (1-l) s'^2 + l (1-l) (mu - mu')^2).
  void update(const std::vector<std::int32_t>& positives, const std::vector<std::int32_t>& negatives, int features,
              double learning_rate);
  ScoreTerms terms(double min_sigma) const;
};

// H(v) of one sample from its m feature values, in the kernels' order of operations.
float score(const ScoreTerms& terms, const std::int32_t* values, int features);

// What the device does for one frame.
struct FrameSetup {
  int frame_width = 0, frame_height = 0;
  FeatureBank bank;
  std::vector<Offset> coarse, fine, positives;  // fixed for the tracker
};
FrameSetup make_frame_setup(int frame_width, int frame_height, int box_w, int box_h, const FctParams& params);

struct FrameInput {
  Position start;                // clamped so that the box is inside the frame
  bool search = true;            // false: no search, train at `start` (the first frame)
  std::vector<Offset> negatives; // this frame's negative offsets
};

struct FrameResult {
  Position coarse_best, best;
  float coarse_score = AQV_FCT_INVALID_SCORE, score = AQV_FCT_INVALID_SCORE;
  std::vector<float> coarse_scores, fine_scores;                      // per offset
  std::vector<std::int32_t> positive_features, negative_features;    // per offset x feature (0 when invalid)
  std::vector<std::uint8_t> positive_valid, negative_valid;          // per offset
};

// `classifier terms` may be empty when search is false. The integral image is of the frame.
FrameResult run_frame(const FrameSetup& setup, const std::vector<std::uint32_t>& integral, const ScoreTerms& terms,
                      const FrameInput& input);

// True when a box_w x box_h box at p lies inside the frame.
inline bool fits(Position p, int box_w, int box_h, int frame_w, int frame_h) {
  return p.x >= 0 && p.y >= 0 && p.x + box_w <= frame_w && p.y + box_h <= frame_h;
}

}  // namespace aquavis::reference::fct
