// The per-pixel GMM and GBM updates of reference/background.hpp, pinned operation by operation.
// `stride` is the distance between planes (the number of pixels); x holds the pixel's C samples.
#pragma once
#include <cstddef>
#include <cstdint>
#include <utility>

#include "aquavis/reference/background.hpp"

namespace aquavis::reference {

// Returns true when the pixel is foreground.
inline bool gmm_pixel(float* weight, float* variance, float* mean, std::size_t stride, const float* x,
                      const BackgroundConstants& k) {
  const int K = k.components, C = k.channels;
  auto w = [&](int j) -> float& { return weight[std::size_t(j) * stride]; };
  auto var = [&](int j) -> float& { return variance[std::size_t(j) * stride]; };
  auto mu = [&](int j, int c) -> float& { return mean[std::size_t(j * C + c) * stride]; };
  auto distance2 = [&](int j) {
    float d2 = 0.0f;
    for (int c = 0; c < C; ++c) {
      const float diff = x[c] - mu(j, c);
      d2 = d2 + diff * diff;
    }
    return d2;
  };
  int hit = -1;
  for (int j = 0; j < K; ++j)
    if (w(j) > 0.0f && distance2(j) < k.match2 * var(j)) {
      hit = j;
      break;
    }
  if (k.alpha > 0.0f) {
    for (int j = 0; j < K; ++j) {
      if (!(w(j) > 0.0f)) continue;
      w(j) = j == hit ? w(j) + k.alpha * (1.0f - w(j)) : w(j) - k.alpha * w(j);
      if (w(j) < AQV_GMM_MIN_WEIGHT) w(j) = 0.0f;
    }
    if (hit >= 0) {
      float d2 = 0.0f;
      for (int c = 0; c < C; ++c) {
        const float diff = x[c] - mu(hit, c);
        const float m = mu(hit, c) + k.alpha * diff;
        mu(hit, c) = m < AQV_BG_MIN_MEAN ? 0.0f : m;
        d2 = d2 + diff * diff;
      }
      const float v = var(hit) + k.alpha * (d2 - var(hit));
      var(hit) = v > k.var_min ? v : k.var_min;
    } else {
      hit = K - 1;
      w(hit) = k.weight0;
      var(hit) = k.var0;
      for (int c = 0; c < C; ++c) mu(hit, c) = x[c];
    }
    // Stable insertion sort by fitness w / sigma, descending; `hit` follows its component.
    for (int j = 1; j < K; ++j)
      for (int i = j; i > 0; --i) {
        const float a = w(i) * w(i) * var(i - 1), b = w(i - 1) * w(i - 1) * var(i);
        if (!(a > b)) break;  // component i is not fitter than i-1: stays behind it
        std::swap(w(i), w(i - 1));
        std::swap(var(i), var(i - 1));
        for (int c = 0; c < C; ++c) std::swap(mu(i, c), mu(i - 1, c));
        if (hit == i) hit = i - 1;
        else if (hit == i - 1) hit = i;
      }
  }
  if (hit < 0) return true;
  float total = 0.0f, before = 0.0f;
  for (int j = 0; j < K; ++j) {
    if (j == hit) before = total;
    total = total + w(j);
  }
  return before > k.ratio * total;
}

inline bool gbm_pixel(float* weight, float* variance, float* mean, std::size_t stride, const float* x,
                      const BackgroundConstants& k) {
  const int C = k.channels;
  auto mu = [&](int c) -> float& { return mean[std::size_t(c) * stride]; };
  if (!(weight[0] > 0.0f)) {  // the first frame this pixel sees is its background
    if (k.alpha > 0.0f) {
      weight[0] = 1.0f;
      variance[0] = k.var0;
      for (int c = 0; c < C; ++c) mu(c) = x[c];
    }
    return false;
  }
  float d2 = 0.0f;
  for (int c = 0; c < C; ++c) {
    const float diff = x[c] - mu(c);
    d2 = d2 + diff * diff;
  }
  const bool foreground = !(d2 < k.match2 * variance[0]);
  if (k.alpha > 0.0f) {
    const float rate = foreground ? k.alpha * k.foreground_factor : k.alpha;
    for (int c = 0; c < C; ++c) {
      const float m = mu(c) + rate * (x[c] - mu(c));
      mu(c) = m < AQV_BG_MIN_MEAN ? 0.0f : m;
    }
    const float v = variance[0] + rate * (d2 - variance[0]);
    variance[0] = v > k.var_min ? v : k.var_min;
  }
  return foreground;
}

// Shadows (background.hpp): whether pixel x is a shadow of the component with means mu[c * stride] and
// variance var: num = x.mu, den = mu.mu (summed in channel order), then den > 0, num <= den,
// num >= tau den and  sum_c (num mu_c - den x_c)^2 < ((d^2 var) num) num.  No division.
inline bool shadow_of(const float* mu, std::size_t stride, float var, const float* x, const BackgroundConstants& k) {
  const int C = k.channels;
  float num = 0.0f, den = 0.0f;
  for (int c = 0; c < C; ++c) {
    const float m = mu[std::size_t(c) * stride];
    num = num + x[c] * m;
    den = den + m * m;
  }
  if (!(den > 0.0f && num <= den && num >= k.shadow_tau * den)) return false;
  float dist = 0.0f;
  for (int c = 0; c < C; ++c) {
    const float e = num * mu[std::size_t(c) * stride] - den * x[c];
    dist = dist + e * e;
  }
  return dist < k.match2 * var * num * num;
}

// GMM shadows, on the state gmm_pixel left: the background components are j = 0, 1, ... while the
// weights sorted before j are <= T * total (gmm_pixel's `before > ratio * total` is foreground).
inline bool gmm_shadow(const float* weight, const float* variance, const float* mean, std::size_t stride, const float* x,
                       const BackgroundConstants& k) {
  const int K = k.components, C = k.channels;
  float total = 0.0f;
  for (int j = 0; j < K; ++j) total = total + weight[std::size_t(j) * stride];
  float before = 0.0f;
  for (int j = 0; j < K; ++j) {
    if (before > k.ratio * total) return false;  // j and the components after it are not background
    if (shadow_of(mean + std::size_t(j * C) * stride, stride, variance[std::size_t(j) * stride], x, k)) return true;
    before = before + weight[std::size_t(j) * stride];
  }
  return false;
}

// GBM shadows: its one component is the background.
inline bool gbm_shadow(const float* variance, const float* mean, std::size_t stride, const float* x,
                       const BackgroundConstants& k) {
  return shadow_of(mean, stride, variance[0], x, k);
}

// One pixel's update and mask byte: 0 background, 255 foreground, k.shadow_label a foreground shadow.
inline std::uint8_t background_pixel(float* weight, float* variance, float* mean, std::size_t stride, const float* x,
                                     const BackgroundConstants& k) {
  const bool gmm = k.method == AQV_BG_METHOD_GMM;
  const bool foreground = gmm ? gmm_pixel(weight, variance, mean, stride, x, k) : gbm_pixel(weight, variance, mean, stride, x, k);
  if (!foreground) return 0;
  if (k.shadows && (gmm ? gmm_shadow(weight, variance, mean, stride, x, k) : gbm_shadow(variance, mean, stride, x, k)))
    return std::uint8_t(k.shadow_label);
  return 255;
}

}  // namespace aquavis::reference
