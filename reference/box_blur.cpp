#include "aquavis/reference/box_blur.hpp"

#include <cmath>

#include "aquavis/error.hpp"

namespace aquavis::reference {

std::vector<BoxPass> box_passes_for_sigma(double sigma, int passes) {
  if (!(sigma >= 0.0) || !std::isfinite(sigma)) throw Error(ErrorKind::invalid_argument, "sigma must be finite and >= 0");
  if (passes < 1) throw Error(ErrorKind::invalid_argument, "box passes must be >= 1");
  const double t = sigma * sigma / passes;
  // Largest r with r(r+1)/3 <= t; the float guard protects against sqrt rounding at exact boundaries.
  int r = int(std::floor((std::sqrt(1.0 + 12.0 * t) - 1.0) / 2.0));
  while (r > 0 && r * (r + 1.0) / 3.0 > t) --r;
  while ((r + 1.0) * (r + 2.0) / 3.0 <= t) ++r;
  const double a = (2.0 * r + 1.0) * (t - r * (r + 1.0) / 3.0) / (2.0 * ((r + 1.0) * (r + 1.0) - t));
  const double weight = 2.0 * r + 1.0 + 2.0 * a;
  return std::vector<BoxPass>(std::size_t(passes), BoxPass{r, float(a), float(1.0 / weight)});
}

double box_passes_variance(std::span<const BoxPass> passes) {
  double v = 0;
  for (const auto& p : passes) {
    const double r = p.radius, a = p.end_weight;
    v += (r * (r + 1) * (2 * r + 1) / 3.0 + 2 * a * (r + 1) * (r + 1)) / (2 * r + 1 + 2 * a);
  }
  return v;
}

int reflect101(long long i, int n) {
  if (n == 1) return 0;
  const long long period = 2LL * (n - 1);
  long long j = i % period;
  if (j < 0) j += period;
  return int(j < n ? j : period - j);
}

void box_pass_line(float* line, int n, long long stride, const BoxPass& pass, std::span<float> scratch) {
  const int r = pass.radius;
  for (int i = 0; i < n; ++i) scratch[std::size_t(i)] = line[i * stride];
  auto s = [&](long long i) { return scratch[std::size_t(reflect101(i, n))]; };
  float sum = 0.0f;
  for (long long j = -r; j <= r; ++j) sum = sum + s(j);
  for (int i = 0; i < n; ++i) {
    if (i > 0) {
      sum = sum + s(i + r);
      sum = sum - s(i - r - 1LL);
    }
    const float ends = s(i - r - 1LL) + s(i + r + 1LL);
    line[i * stride] = (sum + pass.end_weight * ends) * pass.inv_weight;
  }
}

void box_blur(std::span<float> plane, int w, int h, std::span<const BoxPass> passes) {
  std::vector<float> scratch(std::size_t(w > h ? w : h));
  for (const auto& pass : passes)
    for (int x = 0; x < w; ++x) box_pass_line(plane.data() + x, h, w, pass, scratch);
  for (const auto& pass : passes)
    for (int y = 0; y < h; ++y) box_pass_line(plane.data() + std::size_t(y) * std::size_t(w), w, 1, pass, scratch);
}

}  // namespace aquavis::reference
