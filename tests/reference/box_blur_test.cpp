// The stacked extended-box blur of the reference: variance, border rule, closed-form sums.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "aquavis/reference/box_blur.hpp"

using namespace aquavis::reference;

TEST(BoxBlur, PassesMatchTheRequestedVarianceExactly) {
  for (double sigma : {0.3, 1.0, 5.0, 24.0, 48.0, 80.0, 250.0})
    for (int passes : {1, 3, 4}) {
      const auto p = box_passes_for_sigma(sigma, passes);
      ASSERT_EQ(int(p.size()), passes);
      EXPECT_NEAR(box_passes_variance(p), sigma * sigma, 1e-4 * sigma * sigma) << "sigma " << sigma;
      EXPECT_GE(p[0].end_weight, 0.0f);
      EXPECT_LT(p[0].end_weight, 1.0f);
    }
}

TEST(BoxBlur, Reflect101MirrorsWithoutRepeatingTheEdge) {
  // n = 5: ... 2 1 | 0 1 2 3 4 | 3 2 1 0 1 ...
  const int expected[] = {4, 3, 2, 1, 0, 1, 2, 3, 4, 3, 2, 1, 0, 1, 2};  // i = -4 .. 10
  for (int i = -4; i <= 10; ++i) EXPECT_EQ(reflect101(i, 5), expected[i + 4]) << i;
  EXPECT_EQ(reflect101(-1000, 1), 0);
  EXPECT_EQ(reflect101(7, 2), 1);
  EXPECT_EQ(reflect101(-3, 2), 1);
}

TEST(BoxBlur, PlainBoxEqualsDirectSumIncludingSupportsLongerThanTheLine) {
  for (int n : {1, 2, 7, 40})
    for (int r : {0, 1, 3, 25, 90}) {
      std::vector<float> line(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i) line[std::size_t(i)] = float((i * 37) % 11 + 1);
      const std::vector<float> original = line;
      std::vector<float> scratch(static_cast<std::size_t>(n));
      const BoxPass pass{r, 0.0f, float(1.0 / (2 * r + 1))};
      box_pass_line(line.data(), n, 1, pass, scratch);
      for (int i = 0; i < n; ++i) {
        double sum = 0;
        for (int j = i - r; j <= i + r; ++j) sum += original[std::size_t(reflect101(j, n))];
        EXPECT_NEAR(line[std::size_t(i)], sum / (2 * r + 1), 1e-5 * sum / (2 * r + 1)) << "n " << n << " r " << r << " i " << i;
      }
    }
}

TEST(BoxBlur, ExtendedEndsAddTheirWeight) {
  std::vector<float> line{1, 2, 3, 4, 5, 6, 7};
  std::vector<float> scratch(line.size());
  const BoxPass pass{1, 0.5f, 1.0f / 4.0f};  // weights .5 1 1 1 .5
  box_pass_line(line.data(), 7, 1, pass, scratch);
  EXPECT_FLOAT_EQ(line[3], (0.5f * 2 + 3 + 4 + 5 + 0.5f * 6) / 4);
  EXPECT_FLOAT_EQ(line[0], (0.5f * 3 + 2 + 1 + 2 + 0.5f * 3) / 4);  // mirrored: 3 2 | 1 | 2 3
}

TEST(BoxBlur, ConstantPlaneStaysConstant) {
  const int w = 31, h = 17;
  std::vector<float> plane(std::size_t(w * h), 200.0f);
  const auto passes = box_passes_for_sigma(48.0, 3);
  box_blur(plane, w, h, passes);
  for (float v : plane) EXPECT_NEAR(v, 200.0f, 200.0f * 1e-5f);
}

TEST(BoxBlur, ImpulseResponseConservesMassAndHasTheGaussianVariance) {
  const int w = 401, h = 401;
  std::vector<float> plane(std::size_t(w * h), 0.0f);
  plane[std::size_t(200 * w + 200)] = 1.0f;
  const double sigma = 12.0;
  box_blur(plane, w, h, box_passes_for_sigma(sigma, 3));
  double mass = 0, var_x = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double v = plane[std::size_t(y * w + x)];
      mass += v;
      var_x += v * (x - 200) * (x - 200);
    }
  EXPECT_NEAR(mass, 1.0, 1e-4);
  EXPECT_NEAR(var_x / mass, sigma * sigma, 0.01 * sigma * sigma);
  EXPECT_FLOAT_EQ(plane[std::size_t(200 * w + 190)], plane[std::size_t(200 * w + 210)]);  // symmetric
}
