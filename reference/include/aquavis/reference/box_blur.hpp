// Gaussian approximation by stacked extended box filters (Gwosdek, Grewenig, Bruhn, Weickert 2011):
// O(1) per pixel whatever sigma is. One pass averages 2r+1 samples with weight 1 plus the two next ones
// with weight a in [0, 1), which matches the variance sigma^2/passes exactly:
//   a = (2r+1)(t - r(r+1)/3) / (2((r+1)^2 - t)),  t = sigma^2 / passes,  r = max r with r(r+1)/3 <= t.
// Border: reflect-101 (mirror without repeating the edge pixel), applied again and again when the
// support exceeds the image. The running sum's order of operations is pinned so backends match bit for bit.
#pragma once
#include <span>
#include <vector>

namespace aquavis::reference {

struct BoxPass {
  int radius = 0;         // r
  float end_weight = 0;   // a
  float inv_weight = 1;   // 1 / (2r + 1 + 2a)
};

std::vector<BoxPass> box_passes_for_sigma(double sigma, int passes);
// Variance of the stacked passes (for tests): sum over passes of (r(r+1)(2r+1)/3 + 2a(r+1)^2) / W.
double box_passes_variance(std::span<const BoxPass> passes);

// Reflect-101 index of i into [0, n).
int reflect101(long long i, int n);

// One pass along a line of n samples with element stride `stride` (in elements), in place via `scratch`
// (n floats). Pinned arithmetic:
//   S = sum_{j=-r..r} x[m(j)] in increasing j;  for i > 0: S = (S + x[m(i+r)]) - x[m(i-r-1)];
//   E = x[m(i-r-1)] + x[m(i+r+1)];  y[i] = (S + a*E) * inv_weight.
void box_pass_line(float* line, int n, long long stride, const BoxPass& pass, std::span<float> scratch);

// All passes along columns, then all passes along rows, of a w x h plane (row-major, tight).
void box_blur(std::span<float> plane, int w, int h, std::span<const BoxPass> passes);

}  // namespace aquavis::reference
