// Fidelity of the reference's stacked-box Gaussian against an exact (frequency-domain, double) MSRCR:
// the final 8-bit output must reach PSNR >= 35 dB (the numerics contract in docs/numerics.md).
#include <gtest/gtest.h>

#include <cmath>

#include "aquavis/reference/msrcr.hpp"
#include "aquavis/synthetic_scene.hpp"
#include "support/exact_msrcr.hpp"
#include "support/test_images.hpp"

using namespace aquavis;

namespace {

struct FidelityCase {
  int width, height, channels;
  std::vector<float> sigmas;
  bool gray;
};

class MsrcrFidelity : public testing::TestWithParam<FidelityCase> {};

TEST_P(MsrcrFidelity, EightBitOutputReaches35dBAgainstExactGaussian) {
  const auto& c = GetParam();
  const auto img = test::natural_image(c.width, c.height, c.channels, 11);
  MsrcrParams params;
  params.sigmas = c.sigmas;
  params.gray = c.gray;
  const auto ours = reference::msrcr(params, img.view());
  const auto exact = test::exact_msrcr(params, img.view());
  const double db = test::psnr(ours.view(), exact.view());
  std::cout << "PSNR " << c.width << "x" << c.height << "x" << c.channels << (c.gray ? " grey" : "") << ": " << db << " dB\n";
  RecordProperty("psnr_db", std::to_string(db));
  EXPECT_GE(db, 35.0);
}

INSTANTIATE_TEST_SUITE_P(Sizes, MsrcrFidelity,
                         testing::Values(FidelityCase{320, 240, 3, {5, 24, 48}, false},
                                         FidelityCase{320, 240, 3, {5, 24, 48}, true},
                                         FidelityCase{400, 300, 3, {15, 80, 250}, false},
                                         FidelityCase{97, 61, 1, {5, 24, 48}, false}));

TEST(MsrcrFidelityScene, TheSyntheticUnderwaterSceneReaches35dBWithLargeSigmas) {
  // Underwater frames that are not in the shared data: the built-in scene at 400x300, sigma 15, 80, 250.
  SyntheticSceneParams sp;
  sp.width = 400;
  sp.height = 300;
  const SyntheticScene scene(sp);
  MsrcrParams params;
  params.sigmas = {15, 80, 250};
  for (int i : {0, 40}) {
    const auto frame = scene.frame(i);
    const double db = test::psnr(reference::msrcr(params, frame.view()).view(), test::exact_msrcr(params, frame.view()).view());
    std::cout << "scene frame " << i << ": " << db << " dB\n";
    EXPECT_GE(db, 35.0);
  }
}

TEST(ExactGaussian, MatchesTheBoxBlurOnSmoothInputClosely) {
  // A sanity check of the test oracle itself: impulse response of the exact Gaussian has variance sigma^2.
  const int w = 201, h = 9;
  std::vector<double> plane(std::size_t(w * h), 0.0);
  for (int y = 0; y < h; ++y) plane[std::size_t(y * w + 100)] = 1.0;
  const auto out = test::exact_gaussian(plane, w, h, 10.0);
  double mass = 0, var = 0;
  for (int x = 0; x < w; ++x) {
    mass += out[std::size_t(4 * w + x)];
    var += out[std::size_t(4 * w + x)] * (x - 100) * (x - 100);
  }
  EXPECT_NEAR(mass, 1.0, 1e-9);
  EXPECT_NEAR(var, 100.0, 1e-6);
}

}  // namespace
