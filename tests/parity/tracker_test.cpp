// The FCT tracker on every device, on scenes the test makes: it follows a moving textured target, every
// backend gives the CPU backend's boxes exactly (the scorer is bit-exact), boxes stay inside the image,
// bad initial boxes are clear errors, and an occluded target is predicted, then lost.
#include <gtest/gtest.h>

#include <random>

#include "aquavis/error.hpp"
#include "aquavis/kalman.hpp"
#include "aquavis/tracker.hpp"
#include "support/backends.hpp"

using namespace aquavis;

namespace {

constexpr int kW = 160, kH = 120;

// A textured patch moving at constant velocity over a textured background; `hidden` frames replace it
// by background (an occlusion).
HostImage scene(int t, bool hidden = false) {
  HostImage img(ImageDesc{kW, kH, 1, PixelFormat::u8});
  std::mt19937 bg(7);
  for (auto& b : img.bytes) b = std::uint8_t(60 + bg() % 40);
  if (!hidden) {
    const int x0 = 20 + 3 * t, y0 = 30 + 2 * t;
    for (int y = 0; y < 24; ++y)
      for (int x = 0; x < 20; ++x)
        if (x0 + x < kW && y0 + y < kH) img.view().row(y0 + y)[x0 + x] = std::uint8_t((x / 4 + y / 4) % 2 ? 230 : 20);
  }
  return img;
}
Box truth(int t) { return {20.0 + 3 * t, 30.0 + 2 * t, 20, 24}; }

class TrackerOnDevice : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(TrackerOnDevice, FollowsAMovingTargetWithTheCpuBackendsBoxes) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  auto cpu = open_device(Backend::cpu, 0);
  auto tracker = make_fct_tracker(*device, FctParams{});
  auto reference = make_fct_tracker(*cpu, FctParams{});
  EXPECT_EQ(tracker->init(scene(0).view(), truth(0)).box, truth(0));
  reference->init(scene(0).view(), truth(0));
  for (int t = 1; t < 30; ++t) {
    const TrackResult r = tracker->update(scene(t).view());
    const TrackResult want = reference->update(scene(t).view());
    ASSERT_EQ(r.box, want.box) << "frame " << t;
    EXPECT_EQ(r.score, want.score) << "frame " << t;
    EXPECT_EQ(r.state, TrackState::tracking) << "frame " << t;
    EXPECT_GT(iou(r.box, truth(t)), 0.6) << "frame " << t;
    EXPECT_GE(r.box.x, 0);
    EXPECT_LE(r.box.x + r.box.w, kW);
  }
}

TEST_P(TrackerOnDevice, AnOccludedTargetIsPredictedThenLost) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  FctParams p;
  p.max_predicted = 3;
  auto tracker = make_fct_tracker(*device, p);
  tracker->init(scene(0).view(), truth(0));
  for (int t = 1; t < 10; ++t) ASSERT_EQ(tracker->update(scene(t).view()).state, TrackState::tracking);
  std::vector<TrackState> states;
  for (int t = 10; t < 16; ++t) states.push_back(tracker->update(scene(t, true).view()).state);
  EXPECT_EQ(states[0], TrackState::predicted);
  EXPECT_EQ(states.back(), TrackState::lost);
}

TEST_P(TrackerOnDevice, BadInitialBoxesAndFramesAreClearErrors) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  auto tracker = make_fct_tracker(*device, FctParams{});
  EXPECT_THROW(tracker->update(scene(0).view()), Error);  // not started
  EXPECT_THROW(tracker->init(scene(0).view(), Box{10, 10, 0, 20}), Error);
  EXPECT_THROW(tracker->init(scene(0).view(), Box{kW + 5.0, 10, 20, 20}), Error);
  EXPECT_THROW(tracker->init(scene(0).view(), Box{std::nan(""), 10, 20, 20}), Error);
  EXPECT_THROW(tracker->init(scene(0).view(), Box{0, 0, kW, kH}), Error);  // no room for background samples
  // Partly outside: clipped.
  const TrackResult r = tracker->init(scene(0).view(), Box{-5.5, 30, 25.5, 24});
  EXPECT_EQ(r.box, (Box{0, 30, 20, 24}));
  HostImage other(ImageDesc{kW + 1, kH, 1, PixelFormat::u8});
  EXPECT_THROW(tracker->update(other.view()), Error);
}

INSTANTIATE_TEST_SUITE_P(AllDevices, TrackerOnDevice, testing::ValuesIn(test::device_cases()), test::case_name);

TEST(Kalman, ConstantVelocityAndAccelerationFollowTheirMotion) {
  for (KalmanModel model : {KalmanModel::constant_velocity, KalmanModel::constant_acceleration}) {
    KalmanPredictor k(model, 0.01, 1.0);
    k.reset({0, 0});
    Point2 p{};
    for (int t = 1; t <= 30; ++t) {
      p = k.predict();
      k.correct({3.0 * t, -2.0 * t});
    }
    p = k.predict();
    EXPECT_NEAR(p.x, 93, 1.0) << int(model);
    EXPECT_NEAR(p.y, -62, 1.0) << int(model);
    EXPECT_NEAR(k.velocity().x, 3, 0.2) << int(model);
  }
  KalmanPredictor off(KalmanModel::off, 1, 1);
  off.reset({5, 6});
  off.correct({7, 8});
  EXPECT_EQ(off.predict().x, 7);
}

// The interacting model follows steady motion as CV does, and when the target stops it comes back to
// the last position within a few frames, where CV keeps extrapolating its old velocity for many.
TEST(Kalman, InteractingModelsStopWhenTheTargetStops) {
  KalmanPredictor cv(KalmanModel::constant_velocity, 0.01, 4.0), imm(KalmanModel::interacting, 0.01, 4.0);
  cv.reset({0, 0});
  imm.reset({0, 0});
  auto step = [&](Point2 z) {
    const Point2 a = cv.predict(), b = imm.predict();
    cv.correct(z);
    imm.correct(z);
    return std::pair{std::hypot(a.x - z.x, a.y - z.y), std::hypot(b.x - z.x, b.y - z.y)};
  };
  std::pair<double, double> error;
  for (int t = 1; t <= 40; ++t) error = step({5.0 * t, 0});
  EXPECT_LT(error.first, 1.0);
  EXPECT_LT(error.second, 1.0);
  EXPECT_GT(imm.velocity().x, 4.0);
  for (int t = 0; t < 6; ++t) error = step({200, 0});  // stopped at x = 200
  EXPECT_GT(error.first, 5.0);  // CV: still expects it to move on
  EXPECT_LT(error.second, 1.0);
  EXPECT_LT(std::abs(imm.velocity().x), 1.0);
}

}  // namespace

// At a low frame rate a target's centre jumps back and forth by more than r. With a fixed still step the
// interacting model takes the jumps for a velocity and extrapolates it past the target; with
// still_step_rate the still model's step grows to the jumps, so holding still explains them and the
// prediction stays with the last measured position, as no prediction would.
TEST(Kalman, AnAdaptiveStillStepStopsExtrapolatingJitter) {
  KalmanPredictor fixed(KalmanModel::interacting, 3.0, 25.0), adaptive(KalmanModel::interacting, 3.0, 25.0, 0.1);
  fixed.reset({100, 50});
  adaptive.reset({100, 50});
  double fixed_lead = 0, adaptive_lead = 0;  // mean distance of the prediction from the last measurement
  Point2 last{100, 50};
  for (int t = 1; t <= 60; ++t) {
    const Point2 z{100.0 + (t % 2 ? 12.0 : -12.0), 50.0 + (t % 3 == 0 ? 8.0 : -4.0)};  // jitter, no drift
    const Point2 a = fixed.predict(), b = adaptive.predict();
    if (t > 20) {  // after the mean step has settled
      fixed_lead += std::hypot(a.x - last.x, a.y - last.y) / 40;
      adaptive_lead += std::hypot(b.x - last.x, b.y - last.y) / 40;
    }
    fixed.correct(z);
    adaptive.correct(z);
    last = z;
  }
  EXPECT_LT(adaptive_lead, 0.5 * fixed_lead) << "fixed " << fixed_lead << " px, adaptive " << adaptive_lead << " px";
  // The other models ignore the rate: CV with it predicts exactly as CV without it.
  KalmanPredictor cv(KalmanModel::constant_velocity, 3.0, 25.0), cv_rate(KalmanModel::constant_velocity, 3.0, 25.0, 0.5);
  cv.reset({0, 0});
  cv_rate.reset({0, 0});
  for (int t = 1; t <= 10; ++t) {
    const Point2 a = cv.predict(), b = cv_rate.predict();
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.y, b.y);
    cv.correct({3.0 * t + (t % 2 ? 5 : -5), 0});
    cv_rate.correct({3.0 * t + (t % 2 ? 5 : -5), 0});
  }
}

TEST(Kalman, TheInnovationGateUsesTheVelocityOnlyWhileItExplainsTheMotion) {
  // Steady motion (3 px/frame): the gate opens after 3 measurements and the prediction leads like plain CV.
  KalmanPredictor cv(KalmanModel::constant_velocity, 3.0, 25.0), gated(KalmanModel::constant_velocity, 3.0, 25.0, 0, 6.0);
  cv.reset({0, 0});
  gated.reset({0, 0});
  for (int t = 1; t <= 20; ++t) {
    const Point2 a = cv.predict(), b = gated.predict();
    if (t <= 3) {
      EXPECT_EQ(b.x, 3.0 * (t - 1)) << "closed until 3 measurements: the last position, frame " << t;
    }
    if (t > 8) {
      EXPECT_TRUE(gated.gate_open()) << t;
      EXPECT_EQ(a.x, b.x) << t;
    }
    cv.correct({3.0 * t, 0});
    gated.correct({3.0 * t, 0});
  }
  // A jump no velocity explains (40 px against r = 25 px^2) closes it: the search stays at the last position.
  (void)gated.predict();
  gated.correct({3.0 * 21 + 40, 0});
  EXPECT_FALSE(gated.gate_open());
  const Point2 held = gated.predict();
  EXPECT_EQ(held.x, 3.0 * 21 + 40);
  // Without a gate, and with model off, nothing changes.
  KalmanPredictor off(KalmanModel::off, 1, 1, 0, 6.0);
  off.reset({5, 5});
  EXPECT_TRUE(off.gate_open());
  EXPECT_EQ(off.predict().x, 5.0);
}
