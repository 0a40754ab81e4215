// The detector on every device, on synthetic frames the test makes: what it reports equals the
// reference composition (model, morphology, regions), and its user-facing rules hold -- region of
// interest, global-change guard, reduced-frame mode mapped back to full resolution, target rules.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "aquavis/detector.hpp"
#include "aquavis/error.hpp"
#include "aquavis/reference/background.hpp"
#include "aquavis/reference/downscale.hpp"
#include "aquavis/reference/morphology.hpp"
#include "aquavis/reference/regions.hpp"
#include "aquavis/synthetic_scene.hpp"
#include "support/backends.hpp"

using namespace aquavis;

namespace {

// A grey textured background with noise, `level` added, and bright squares at the given boxes.
HostImage frame_with(int w, int h, int t, const std::vector<Box>& squares, int level = 0) {
  HostImage img(ImageDesc{w, h, 1, PixelFormat::u8});
  std::mt19937 rng(static_cast<std::uint32_t>(t));
  std::uniform_int_distribution<int> noise(-3, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      int v = 70 + (x / 8 + y / 8) % 2 * 20 + noise(rng) + level;
      for (const Box& b : squares)
        if (x >= b.x && x < b.x + b.w && y >= b.y && y < b.y + b.h) v = 230;
      img.view().row(y)[x] = std::uint8_t(std::clamp(v, 0, 255));
    }
  return img;
}

class DetectorOnDevice : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(DetectorOnDevice, EqualsTheReferenceCompositionOnTheSyntheticScene) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  SyntheticSceneParams sp;
  sp.width = 160;
  sp.height = 120;
  const SyntheticScene scene(sp);
  DetectorParams params;
  Detector detector(*device, params);
  auto state = reference::make_background_state(params.background, ImageDesc{160, 120, 3, PixelFormat::u8});
  HostImage mask(ImageDesc{160, 120, 1, PixelFormat::u8});
  int hits = 0;
  for (int t = 0; t < 40; ++t) {
    const HostImage img = scene.frame(t);
    reference::background_update(params.background, state, img.view(), mask.view());
    reference::apply_morphology(mask.view(), params.regions.morphology);
    const auto want = reference::connected_regions(mask.view(), params.regions.min_area);
    const Detection d = detector.detect(img.view());
    ASSERT_EQ(d.mask.bytes, mask.bytes) << "frame " << t;
    ASSERT_EQ(d.regions.size(), want.size()) << "frame " << t;
    for (std::size_t i = 0; i < want.size(); ++i) {
      EXPECT_EQ(d.regions[i].box, want[i].box);
      EXPECT_EQ(d.regions[i].cx, want[i].cx);
    }
    if (d.target && iou(d.target->box, scene.target_box(t)) > 0.3) ++hits;
  }
  EXPECT_GT(hits, 20) << "the fish should be the target in most frames after the warm start";
}

TEST_P(DetectorOnDevice, NothingOutsideTheRegionOfInterestIsForeground) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const int w = 96, h = 64;
  Detector detector(*device, DetectorParams{});
  HostImage roi(ImageDesc{w, h, 1, PixelFormat::u8});
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) roi.view().row(y)[x] = x < w / 2 ? 255 : 0;
  detector.set_roi(roi.view());  // before the first frame: kept until the size is known
  for (int t = 0; t < 10; ++t) detector.detect(frame_with(w, h, t, {}).view());
  // One square inside the region of interest, one outside.
  const Detection d = detector.detect(frame_with(w, h, 10, {{10, 20, 12, 12}, {70, 20, 12, 12}}).view());
  ASSERT_EQ(d.regions.size(), 1u);
  EXPECT_EQ(d.regions[0].box, (Box{10, 20, 12, 12}));
  for (int y = 0; y < h; ++y)
    for (int x = w / 2; x < w; ++x) ASSERT_EQ(d.mask.view().row(y)[x], 0) << x << "," << y;
  HostImage wrong(ImageDesc{w + 1, h, 1, PixelFormat::u8});
  EXPECT_THROW(detector.set_roi(wrong.view()), Error);
}

TEST_P(DetectorOnDevice, AGlobalChangeIsReportedAndRelearntInsteadOfOneGiantRegion) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const int w = 96, h = 64;
  Detector detector(*device, DetectorParams{});
  for (int t = 0; t < 30; ++t) EXPECT_FALSE(detector.detect(frame_with(w, h, t, {}).view()).global_change);
  // The light changes at once (a cloud, auto-exposure): almost every pixel flips.
  const Detection flash = detector.detect(frame_with(w, h, 30, {}, 60).view());
  EXPECT_TRUE(flash.global_change);
  EXPECT_GT(flash.foreground_fraction, 0.5);
  EXPECT_TRUE(flash.regions.empty());
  EXPECT_FALSE(flash.target);
  EXPECT_EQ(detector.model().frames_learned(), 0) << "the warm start begins again";
  // The model re-learns the new light in one frame; a target is found again soon after.
  for (int t = 31; t < 36; ++t) {
    const Detection d = detector.detect(frame_with(w, h, t, {}, 60).view());
    EXPECT_FALSE(d.global_change) << "frame " << t;
    EXPECT_TRUE(d.regions.empty()) << "frame " << t;
  }
  const Detection d = detector.detect(frame_with(w, h, 36, {{40, 20, 10, 10}}, 60).view());
  ASSERT_TRUE(d.target);
  EXPECT_EQ(d.target->box, (Box{40, 20, 10, 10}));
}

// With shadows (label 127) a shadow over most of the frame is neither foreground nor a global change:
// the guard, the foreground share and the regions count 255 only; the mask is the reference's.
TEST_P(DetectorOnDevice, AShadowOverMostOfTheFrameIsNoGlobalChangeAndNoRegion) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const int w = 96, h = 64;
  DetectorParams params;
  params.background.shadows = true;
  params.background.shadow_label = 127;
  DetectorParams plain_params;
  Detector detector(*device, params), plain(*device, plain_params);
  auto state = reference::make_background_state(params.background, ImageDesc{w, h, 1, PixelFormat::u8});
  HostImage mask(ImageDesc{w, h, 1, PixelFormat::u8});
  for (int t = 0; t <= 30; ++t) {
    HostImage img = frame_with(w, h, t, t == 30 ? std::vector<Box>{{40, 20, 10, 10}} : std::vector<Box>{});
    if (t == 30)  // a cloud's shadow over all but the left eighth; the square stays bright
      for (int y = 0; y < h; ++y)
        for (int x = w / 8; x < w; ++x) {
          std::uint8_t& v = img.view().row(y)[x];
          if (v != 230) v = std::uint8_t(0.7f * float(v));
        }
    reference::background_update(params.background, state, img.view(), mask.view());
    reference::apply_morphology(mask.view(), params.regions.morphology);
    const Detection d = detector.detect(img.view());
    const Detection p = plain.detect(img.view());
    ASSERT_EQ(d.mask.bytes, mask.bytes) << "frame " << t;
    if (t < 30) continue;
    EXPECT_GT(std::count(d.mask.bytes.begin(), d.mask.bytes.end(), std::uint8_t(127)), w * h / 2);
    EXPECT_FALSE(d.global_change);
    EXPECT_EQ(d.foreground_fraction, 100.0 / double(w * h)) << "the square alone is foreground";
    ASSERT_EQ(d.regions.size(), 1u);
    EXPECT_EQ(d.regions[0].box, (Box{40, 20, 10, 10}));
    EXPECT_TRUE(p.global_change) << "without shadows the cloud is a global change";
  }
}

TEST_P(DetectorOnDevice, TheGuardCanBeSwitchedOff) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  DetectorParams params;
  params.global_change_fraction = 1.0;
  Detector detector(*device, params);
  for (int t = 0; t < 30; ++t) detector.detect(frame_with(96, 64, t, {}).view());
  const Detection flash = detector.detect(frame_with(96, 64, 30, {}, 60).view());
  EXPECT_FALSE(flash.global_change);
  ASSERT_FALSE(flash.regions.empty());
  EXPECT_GT(flash.target->area, 96 * 64 / 2);
}

TEST_P(DetectorOnDevice, AReducedFrameGivesFullResolutionBoxes) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const int w = 160, h = 120;
  DetectorParams params;
  params.downscale = 4;  // 40 x 30: the prototype's idle mode is 160 x 120 of 640 x 480
  params.regions.min_area = 4;
  Detector detector(*device, params);
  for (int t = 0; t < 10; ++t) detector.detect(frame_with(w, h, t, {}).view());
  const Detection d = detector.detect(frame_with(w, h, 10, {{40, 60, 32, 24}}).view());
  EXPECT_EQ(d.scale, 4);
  EXPECT_EQ(d.mask.desc, (ImageDesc{40, 30, 1, PixelFormat::u8}));
  ASSERT_TRUE(d.target);
  EXPECT_EQ(d.target->box, (Box{40, 60, 32, 24}));  // the square is block-aligned: exact after mapping back
  EXPECT_EQ(d.target->area, 32 * 24);
  EXPECT_DOUBLE_EQ(d.target->cx, 40 + 15.5);
  EXPECT_DOUBLE_EQ(d.target->cy, 60 + 11.5);
  const HostImage full = full_frame_mask(d, ImageDesc{w, h, 1, PixelFormat::u8});
  EXPECT_EQ(full.view().row(60)[40], 255);
  EXPECT_EQ(full.view().row(59)[40], 0);
}

TEST_P(DetectorOnDevice, TargetRulesPickTheRegionTheyName) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const int w = 120, h = 80;
  const std::vector<Box> squares{{4, 4, 20, 20}, {56, 36, 8, 8}};  // a big one in a corner, a small one central
  for (TargetRule rule : {TargetRule::largest, TargetRule::nearest_center, TargetRule::nearest_previous}) {
    DetectorParams params;
    params.target = rule;
    Detector detector(*device, params);
    for (int t = 0; t < 10; ++t) detector.detect(frame_with(w, h, t, {}).view());
    const Detection d = detector.detect(frame_with(w, h, 10, squares).view());
    ASSERT_TRUE(d.target);
    ASSERT_EQ(d.regions.size(), 2u);
    EXPECT_EQ(d.target->box, rule == TargetRule::nearest_center ? squares[1] : squares[0]) << int(rule);
    if (rule == TargetRule::nearest_previous) {
      // The big square moves towards the centre and the small one away: the target stays the big one.
      const Detection next = detector.detect(frame_with(w, h, 11, {{8, 6, 20, 20}, {90, 60, 8, 8}}).view());
      ASSERT_TRUE(next.target);
      EXPECT_EQ(next.target->box, (Box{8, 6, 20, 20}));
    }
  }
}

TEST_P(DetectorOnDevice, MaskMinAreaLeavesNoSmallRegionInTheMask) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const int w = 120, h = 80;
  struct Case {
    int downscale;
    const char* morphology;
    std::vector<Box> squares;  // some below min_area (20 full-frame pixels), some above
  };
  const std::vector<Case> cases{
      {1, "ed", {{10, 10, 3, 3}, {30, 10, 4, 4}, {50, 10, 5, 4}, {70, 30, 16, 12}, {20, 50, 3, 5}}},
      {2, "", {{10, 10, 2, 4}, {30, 10, 4, 4}, {50, 10, 6, 4}, {70, 30, 16, 12}, {20, 50, 2, 2}}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE("downscale " + std::to_string(c.downscale) + ", morphology '" + c.morphology + "'");
    DetectorParams params;
    params.downscale = c.downscale;
    params.regions.morphology = c.morphology;
    params.regions.min_area = 20;
    Detector off(*device, params);
    params.regions.mask_min_area = true;
    Detector on(*device, params);
    const std::int64_t block = std::int64_t(c.downscale) * c.downscale;
    const std::int64_t mask_min_area = (params.regions.min_area + block - 1) / block;  // in mask pixels
    bool had_small = false;
    for (int t = 0; t < 14; ++t) {
      std::vector<Box> squares;
      if (t >= 10)
        for (Box b : c.squares) squares.push_back({b.x + 2 * (t - 10), b.y, b.w, b.h});
      const HostImage frame = frame_with(w, h, t, squares);
      const Detection d_off = off.detect(frame.view()), d_on = on.detect(frame.view());
      ASSERT_EQ(d_on.foreground_fraction, d_off.foreground_fraction) << "frame " << t << ": counted before the filter";
      ASSERT_EQ(d_on.regions.size(), d_off.regions.size()) << "frame " << t;
      for (std::size_t i = 0; i < d_on.regions.size(); ++i) {
        EXPECT_EQ(d_on.regions[i].box, d_off.regions[i].box);
        EXPECT_EQ(d_on.regions[i].area, d_off.regions[i].area);
        EXPECT_EQ(d_on.regions[i].cx, d_off.regions[i].cx);
      }
      for (const auto& r : reference::connected_regions(d_off.mask.view())) had_small = had_small || r.area < mask_min_area;
      for (const auto& r : reference::connected_regions(d_on.mask.view()))
        ASSERT_GE(r.area * block, params.regions.min_area) << "frame " << t << ": a small region is left in the mask at "
                                                           << r.box.x << "," << r.box.y;
      HostImage want = d_off.mask;
      reference::drop_small_regions(want.view(), mask_min_area);
      ASSERT_EQ(d_on.mask.bytes, want.bytes) << "frame " << t;
    }
    EXPECT_TRUE(had_small) << "without the option the mask should hold regions below min_area";
  }
}

TEST_P(DetectorOnDevice, ASizeChangeAndBadParametersAreClearErrors) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  Detector detector(*device, DetectorParams{});
  detector.detect(frame_with(64, 48, 0, {}).view());
  EXPECT_THROW(detector.detect(frame_with(65, 48, 1, {}).view()), Error);
  DetectorParams bad;
  bad.downscale = 9;
  EXPECT_THROW(Detector(*device, bad), Error);
  bad = DetectorParams{};
  bad.global_change_fraction = 0;
  EXPECT_THROW(Detector(*device, bad), Error);
  bad = DetectorParams{};
  bad.regions.morphology = "open";
  EXPECT_THROW(Detector(*device, bad), Error);
}

INSTANTIATE_TEST_SUITE_P(AllDevices, DetectorOnDevice, testing::ValuesIn(test::device_cases()), test::case_name);

}  // namespace
