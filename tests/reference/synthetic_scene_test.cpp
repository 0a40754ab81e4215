// The synthetic scene's fish paths: the figure-of-eight pinned to what it has always drawn (tests and
// documented numbers depend on it), and the seeded burst-and-glide `wander` path: deterministic, different
// per seed, inside the frame, with bounded speed, and with both bursts and near-still glides.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "aquavis/error.hpp"
#include "aquavis/synthetic_scene.hpp"

using namespace aquavis;

namespace {

std::uint64_t fnv1a(const HostImage& image) {
  std::uint64_t h = 1469598103934665603ull;
  for (const std::uint8_t b : image.bytes) h = (h ^ b) * 1099511628211ull;
  return h;
}

double step_px(const Box& a, const Box& b) { return std::hypot(b.cx() - a.cx(), b.cy() - a.cy()); }

SyntheticSceneParams wander(std::uint32_t seed, int frames = 600) {
  SyntheticSceneParams p;
  p.frames = frames;
  p.seed = seed;
  p.path = FishPath::wander;
  return p;
}

struct Pin {
  int index;
  std::uint64_t pixels;
  Box box;
};

TEST(SyntheticScene, FigureEightDrawsWhatItAlwaysHas) {
  // Computed on the code before the wander path existed (commit f1ef2d1): pixels (FNV-1a of B,G,R bytes)
  // and true boxes, bit for bit.
  const Pin defaults[] = {
      {0, 0x15de33ac0cdf4e49ull, {178.96892780738634, 93.765000000000001, 30.149999999999977, 14.069999999999993}},
      {37, 0xb9fdb7889ffbdb0aull, {248.79429681668304, 80.98825989766469, 29.747794120598058, 13.882303922945766}}};
  const Pin small_fast_seed5[] = {
      {0, 0xb1c4cc0f2b11e27dull, {89.484463903693168, 46.8825, 15.074999999999989, 7.0349999999999966}},
      {37, 0xea56659c3b7def92ull, {39.627250085289099, 59.079018082132897, 15.458940758094428, 7.2141723537773927}}};
  const SyntheticScene a{SyntheticSceneParams{}};
  const SyntheticScene b(SyntheticSceneParams{160, 120, 12, 15.0, 2.0, 5});
  EXPECT_EQ(a.params().path, FishPath::figure_eight);
  for (const auto& [scene, pins] : {std::pair{&a, defaults}, std::pair{&b, small_fast_seed5}})
    for (int k = 0; k < 2; ++k) {
      const Pin& pin = pins[k];
      EXPECT_EQ(fnv1a(scene->frame(pin.index)), pin.pixels) << "frame " << pin.index;
      EXPECT_EQ(scene->target_box(pin.index), pin.box) << "frame " << pin.index;
    }
}

TEST(SyntheticScene, WanderKeepsTheSeedsSeabed) {
  // The path has its own random stream: away from both fish, a seed's frame is the same with either path.
  SyntheticSceneParams p;
  p.seed = 9;
  const SyntheticScene eight(p);
  p.path = FishPath::wander;
  const SyntheticScene wandering(p);
  for (int i : {0, 60}) {
    const HostImage a = eight.frame(i), b = wandering.frame(i);
    const Box fa = eight.target_box(i), fb = wandering.target_box(i);
    auto inside = [](const Box& box, int x, int y) { return x + 1 > box.x && x < box.x + box.w && y + 1 > box.y && y < box.y + box.h; };
    int compared = 0, differ = 0;
    for (int y = 0; y < p.height; ++y)
      for (int x = 0; x < p.width; ++x) {
        if (inside(fa, x, y) || inside(fb, x, y)) continue;
        const std::size_t at = (static_cast<std::size_t>(y) * static_cast<std::size_t>(p.width) + static_cast<std::size_t>(x)) * 3;
        ++compared;
        differ += a.bytes[at] != b.bytes[at] || a.bytes[at + 1] != b.bytes[at + 1] || a.bytes[at + 2] != b.bytes[at + 2];
      }
    EXPECT_GT(compared, p.width * p.height * 9 / 10);
    EXPECT_EQ(differ, 0) << "frame " << i;
    EXPECT_NE(fa, fb) << "frame " << i;
  }
}

TEST(SyntheticScene, WanderIsAPureFunctionOfParamsAndFrameIndex) {
  const SyntheticScene a(wander(4)), b(wander(4));
  for (int i = 0; i < 600; ++i) ASSERT_EQ(a.target_box(i), b.target_box(i)) << "frame " << i;
  EXPECT_EQ(fnv1a(a.frame(37)), fnv1a(b.frame(37)));
  // A frame past the scene's length walks the path again from time 0 and lands where a longer scene has it.
  const SyntheticScene short_scene(wander(4, 50));
  for (int i : {0, 49, 50, 123, 599}) EXPECT_EQ(short_scene.target_box(i), a.target_box(i)) << "frame " << i;
  EXPECT_EQ(fnv1a(short_scene.frame(123)), fnv1a(a.frame(123)));
  EXPECT_THROW(a.target_box(-1), Error);
}

TEST(SyntheticScene, WanderIsTheSamePathAtAnotherFrameRateSpeedOrSize) {
  const SyntheticScene base(wander(6));
  SyntheticSceneParams p = wander(6);
  p.fps = 30.0;  // frame 2i at 30 fps is frame i at 15 fps
  const SyntheticScene fast_camera(p);
  p = wander(6);
  p.speed = 2.0;  // frame i at speed 2 is frame 2i at speed 1
  const SyntheticScene fast_fish(p);
  p = wander(6);
  p.width = 640;
  p.height = 480;
  const SyntheticScene big(p);
  for (int i = 0; i < 300; ++i) {
    ASSERT_EQ(fast_camera.target_box(2 * i), base.target_box(i)) << "frame " << i;
    ASSERT_EQ(fast_fish.target_box(i), base.target_box(2 * i)) << "frame " << i;
    const Box b = big.target_box(i), s = base.target_box(i);
    ASSERT_NEAR(b.x, 2 * s.x, 1e-9);
    ASSERT_NEAR(b.y, 2 * s.y, 1e-9);
    ASSERT_NEAR(b.w, 2 * s.w, 1e-9);
    ASSERT_NEAR(b.h, 2 * s.h, 1e-9);
  }
}

TEST(SyntheticScene, WanderDiffersWithTheSeed) {
  std::vector<std::vector<Box>> paths;
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    const SyntheticScene scene(wander(seed));
    std::vector<Box> boxes;
    for (int i = 0; i < 600; ++i) boxes.push_back(scene.target_box(i));
    paths.push_back(boxes);
  }
  for (std::size_t a = 0; a < paths.size(); ++a)
    for (std::size_t b = a + 1; b < paths.size(); ++b) {
      double apart = 0;
      for (std::size_t i = 0; i < 600; ++i) apart += step_px(paths[a][i], paths[b][i]) / 600;
      EXPECT_GT(apart, 20.0) << "seeds " << a + 1 << " and " << b + 1 << " swim almost the same path";
    }
  // And it is not the figure-of-eight.
  const SyntheticScene eight{SyntheticSceneParams{}};
  EXPECT_GT(step_px(eight.target_box(100), paths[0][100]) + step_px(eight.target_box(300), paths[0][300]), 1.0);
}

TEST(SyntheticScene, WanderStaysInTheWaterWithBoundedSpeedBurstsAndGlides) {
  // At 15 fps and speed 1 a burst peaks at <= 85 px/s at 320x240 (docs/cli.md): 5.67 px/frame.
  const double max_step = 85.0 / 15.0;
  int frames = 0, above_horizon = 0;
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    const SyntheticScene scene(wander(seed));
    const int W = scene.params().width, H = scene.params().height;
    int still_run = 0, longest_still = 0, fast = 0;
    for (int i = 0; i < 600; ++i) {
      const Box b = scene.target_box(i);
      // Inside the frame with a margin: the box is never clipped (its width is the fish's full 2 rx).
      ASSERT_GT(b.x, 0.0) << "seed " << seed << " frame " << i;
      ASSERT_GT(b.y, 0.0) << "seed " << seed << " frame " << i;
      ASSERT_LT(b.x + b.w, W) << "seed " << seed << " frame " << i;
      ASSERT_LT(b.y + b.h, H) << "seed " << seed << " frame " << i;
      ASSERT_NEAR(b.w, 2 * 15.0 * (0.9 + 0.25 * b.cy() / H), 1e-9);
      // Upper and middle water, crossing the horizon (0.38 H) onto the seabed and back.
      ASSERT_GT(b.cy(), 0.12 * H) << "seed " << seed << " frame " << i;
      ASSERT_LT(b.cy(), 0.78 * H) << "seed " << seed << " frame " << i;
      ++frames;
      above_horizon += b.cy() < 0.38 * H;
      if (i == 0) continue;
      const double d = step_px(scene.target_box(i - 1), b);
      ASSERT_LE(d, max_step + 1e-9) << "seed " << seed << " frame " << i;
      still_run = d < 1.5 ? still_run + 1 : 0;
      longest_still = std::max(longest_still, still_run);
      fast += d > 3.0;
    }
    EXPECT_GE(longest_still, 5) << "seed " << seed << ": no glide";
    EXPECT_GE(fast, 30) << "seed " << seed << ": no bursts";
  }
  EXPECT_GT(above_horizon, frames / 5);
  EXPECT_LT(above_horizon, frames * 3 / 5);
}

TEST(SyntheticScene, WanderSpeedScalesWithSpeedAndWidth) {
  SyntheticSceneParams p = wander(2, 300);
  p.width = 160;
  p.height = 120;
  p.speed = 2.5;
  const SyntheticScene scene(p);
  const double max_step = 85.0 * 160 / 320 * 2.5 / 15.0;
  double fastest = 0;
  for (int i = 1; i < 300; ++i) fastest = std::max(fastest, step_px(scene.target_box(i - 1), scene.target_box(i)));
  EXPECT_LE(fastest, max_step + 1e-9);
  EXPECT_GT(fastest, 0.6 * max_step);
}

}  // namespace
