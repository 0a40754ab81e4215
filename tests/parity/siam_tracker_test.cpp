// The siam tracker on every device, on a scene the test makes: it follows a moving textured target with
// boxes close to the CPU backend's (its ops match the reference within the xcorr/feature tolerances),
// boxes stay inside the image, an occluded target is predicted then lost, and misuse is a clear error.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "aquavis/error.hpp"
#include "aquavis/tracker.hpp"
#include "support/backends.hpp"

using namespace aquavis;

namespace {

constexpr int kW = 200, kH = 150;

HostImage scene(int t, bool hidden = false) {
  HostImage img(ImageDesc{kW, kH, 3, PixelFormat::u8});
  std::mt19937 bg(11);
  for (auto& b : img.bytes) b = std::uint8_t(70 + bg() % 50);
  if (!hidden) {
    const int x0 = 30 + 3 * t, y0 = 40 + t;
    for (int y = 0; y < 30; ++y)
      for (int x = 0; x < 24; ++x)
        for (int c = 0; c < 3; ++c)
          if (x0 + x < kW && y0 + y < kH)
            img.view().row(y0 + y)[(x0 + x) * 3 + c] = std::uint8_t(((x / 6 + y / 6) % 2 ? 220 : 30) + 10 * c);
  }
  return img;
}
Box truth(int t) { return {30.0 + 3 * t, 40.0 + t, 24, 30}; }

class SiamTrackerOnDevice : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(SiamTrackerOnDevice, FollowsAMovingTargetLikeTheCpuBackend) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  auto cpu = open_device(Backend::cpu, 0);
  auto tracker = make_siam_tracker(*device, SiamParams{});
  auto reference = make_siam_tracker(*cpu, SiamParams{});
  EXPECT_EQ(tracker->init(scene(0).view(), truth(0)).box, truth(0));
  reference->init(scene(0).view(), truth(0));
  double iou_sum = 0;
  for (int t = 1; t < 30; ++t) {
    const TrackResult r = tracker->update(scene(t).view());
    const TrackResult want = reference->update(scene(t).view());
    EXPECT_NEAR(r.box.cx(), want.box.cx(), 0.5) << "frame " << t;
    EXPECT_NEAR(r.box.cy(), want.box.cy(), 0.5) << "frame " << t;
    EXPECT_NEAR(r.score, want.score, 1e-3) << "frame " << t;
    EXPECT_EQ(r.state, TrackState::tracking) << "frame " << t << " score " << r.score;
    EXPECT_GE(r.box.x, 0);
    EXPECT_GE(r.box.y, 0);
    EXPECT_LE(r.box.x + r.box.w, kW);
    EXPECT_LE(r.box.y + r.box.h, kH);
    iou_sum += iou(r.box, truth(t));
  }
  EXPECT_GT(iou_sum / 29, 0.6);
}

TEST_P(SiamTrackerOnDevice, AnOccludedTargetIsPredictedThenLost) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  SiamParams p;
  p.max_predicted = 3;
  auto tracker = make_siam_tracker(*device, p);
  tracker->init(scene(0).view(), truth(0));
  for (int t = 1; t < 10; ++t) ASSERT_EQ(tracker->update(scene(t).view()).state, TrackState::tracking) << t;
  std::vector<TrackState> states;
  for (int t = 10; t < 16; ++t) states.push_back(tracker->update(scene(t, true).view()).state);
  EXPECT_EQ(states[0], TrackState::predicted);
  EXPECT_EQ(states.back(), TrackState::lost);
  // The target comes back near where it was lost: tracking again.
  bool found = false;
  for (int t = 16; t < 22 && !found; ++t) found = tracker->update(scene(t).view()).state == TrackState::tracking;
  EXPECT_TRUE(found);
}

TEST_P(SiamTrackerOnDevice, BadInitialBoxesFramesAndParamsAreClearErrors) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  auto tracker = make_siam_tracker(*device, SiamParams{});
  EXPECT_THROW(tracker->update(scene(0).view()), Error);  // not started
  EXPECT_THROW(tracker->init(scene(0).view(), Box{10, 10, 0, 20}), Error);
  EXPECT_THROW(tracker->init(scene(0).view(), Box{kW + 5.0, 10, 20, 20}), Error);
  EXPECT_THROW(tracker->init(scene(0).view(), Box{std::nan(""), 10, 20, 20}), Error);
  const TrackResult r = tracker->init(scene(0).view(), Box{-5.5, 40, 30, 30});
  EXPECT_EQ(r.box, (Box{0, 40, 24.5, 30}));
  HostImage other(ImageDesc{kW + 1, kH, 3, PixelFormat::u8});
  EXPECT_THROW(tracker->update(other.view()), Error);
  SiamParams bad;
  bad.anchor_ratios = {};
  EXPECT_THROW(make_siam_tracker(*device, bad), Error);
  bad = SiamParams{};
  bad.search_cells = bad.exemplar_cells;
  EXPECT_THROW(make_siam_tracker(*device, bad), Error);
  bad = SiamParams{};
  bad.backbone_onnx = "/nonexistent/backbone.onnx";
  // The weights are read when the tracker is made (start-up), not when it starts on a frame.
  try {
    (void)make_siam_tracker(*device, bad);
    ADD_FAILURE() << "a missing backbone must fail when the tracker is made";
  } catch (const Error& e) {
#if AQUAVIS_HAS_DNN
    EXPECT_EQ(e.kind(), ErrorKind::io) << e.what();
    EXPECT_NE(std::string(e.what()).find("/nonexistent/backbone.onnx: no such file"), std::string::npos) << e.what();
#else  // built without OpenCV dnn: no backbone can run, and the message names the build option
    EXPECT_NE(std::string(e.what()).find("built without OpenCV dnn"), std::string::npos) << e.what();
#endif
  }
}

INSTANTIATE_TEST_SUITE_P(AllDevices, SiamTrackerOnDevice, testing::ValuesIn(test::device_cases()), test::case_name);

}  // namespace
