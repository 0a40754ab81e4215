// The detect-then-track pipeline on the built-in synthetic scene, on every device: it wakes on the fish,
// tracks it with FCT, and every backend reports the CPU backend's modes, regions and boxes (every stage
// is bit-exact with its reference); and with its default tracker, nano, it wakes, tracks and names it.
#include <gtest/gtest.h>

#include "aquavis/error.hpp"
#include "aquavis/pipeline.hpp"
#include "aquavis/synthetic_scene.hpp"
#include "support/backends.hpp"

using namespace aquavis;

namespace {

PipelineParams with_fct() {
  PipelineParams p;
  p.tracker = TrackerKind::fct;
  return p;
}

class PipelineOnDevice : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(PipelineOnDevice, WakesOnTheFishAndTracksItWithTheCpuBackendsResults) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  auto cpu = open_device(Backend::cpu, 0);
  const SyntheticScene scene;
  Pipeline pipeline(*device, with_fct());
  Pipeline reference(*cpu, with_fct());
  int woke_at = -1, tracked = 0;
  double iou_sum = 0;
  for (int i = 0; i < 60; ++i) {
    const HostImage frame = scene.frame(i);
    const PipelineFrame got = pipeline.process(frame.view(), i / 15.0);
    const PipelineFrame want = reference.process(frame.view(), i / 15.0);
    ASSERT_EQ(got.mode, want.mode) << "frame " << i;
    ASSERT_EQ(got.regions.size(), want.regions.size()) << "frame " << i;
    ASSERT_EQ(got.track.has_value(), want.track.has_value()) << "frame " << i;
    if (got.track) {
      ASSERT_EQ(got.track->box, want.track->box) << "frame " << i;
      if (woke_at < 0) woke_at = i;
      if (got.track->state != TrackState::lost) {
        ++tracked;
        iou_sum += iou(got.track->box, scene.target_box(i));
        ASSERT_TRUE(got.guidance) << "frame " << i;
        EXPECT_EQ(got.guidance->command, want.guidance->command) << "frame " << i;
      }
    }
  }
  EXPECT_GE(woke_at, 0) << "the pipeline never woke";
  EXPECT_LT(woke_at, 15);
  ASSERT_GT(tracked, 20);
  EXPECT_GT(iou_sum / tracked, 0.3) << "mean IoU of the tracked frames with the fish";
}

TEST(PipelineDefaults, TrackWithTheLearnedTrackerAndSayWhichRan) {
  EXPECT_EQ(PipelineParams{}.tracker, TrackerKind::nano);
  auto cpu = open_device(Backend::cpu, 0);
  const SyntheticScene scene;
  Pipeline pipeline(*cpu, PipelineParams{});
  int tracked = 0;
  double iou_sum = 0;
  for (int i = 0; i < 60; ++i) {
    const HostImage frame = scene.frame(i);
    const PipelineFrame got = pipeline.process(frame.view(), i / 15.0);
    if (!got.track) continue;
    EXPECT_EQ(got.tracker.rfind("nano (", 0), 0u) << got.tracker;
    if (got.track->state != TrackState::lost) {
      ++tracked;
      iou_sum += iou(got.track->box, scene.target_box(i));
    }
  }
  ASSERT_GT(tracked, 20);
  EXPECT_GT(iou_sum / tracked, 0.3) << "mean IoU of the tracked frames with the fish";
}

TEST(Guidance, TurnsClimbsAndClosesInWithADeadBand) {
  const GuidanceParams p;  // set-point 0.25, dead band 0.1
  // A 80x60 box (0.25 of a 320x240 frame) in the centre: hold.
  Guidance g = guidance_for(Box{120, 90, 80, 60}, 320, 240, p);
  EXPECT_DOUBLE_EQ(g.offset_x, 0);
  EXPECT_DOUBLE_EQ(g.size_ratio, 1);
  EXPECT_EQ(g.command, Command::hold);
  // Inside the dead band on every axis: still hold.
  EXPECT_EQ(guidance_for(Box{130, 95, 80, 60}, 320, 240, p).command, Command::hold);
  // Far to the left: turn left, whatever the size.
  g = guidance_for(Box{0, 90, 40, 30}, 320, 240, p);
  EXPECT_LT(g.offset_x, -0.8);
  EXPECT_EQ(g.command, Command::left);
  EXPECT_EQ(guidance_for(Box{120, 200, 80, 40}, 320, 240, p).command, Command::down);
  EXPECT_EQ(guidance_for(Box{150, 112, 20, 15}, 320, 240, p).command, Command::forward);  // small: too far
  EXPECT_EQ(guidance_for(Box{60, 45, 200, 150}, 320, 240, p).command, Command::back);    // large: too close
  GuidanceParams bad;
  bad.dead_band = 1.5;
  EXPECT_THROW(guidance_for(Box{0, 0, 1, 1}, 10, 10, bad), Error);
}

TEST(Guidance, HoldsARangeSetPointWhenTheRangeIsKnown) {
  GuidanceParams p;  // size set-point 0.25, dead band 0.1
  p.range_setpoint = 2.0;
  const Box small{150, 112, 20, 15};  // by its size: too far, forward
  Guidance g = guidance_for(small, 320, 240, p, 2.1);  // 5 % farther than wanted: inside the dead band
  EXPECT_EQ(g.by, GuidanceBasis::range);
  ASSERT_TRUE(g.range_ratio);
  EXPECT_DOUBLE_EQ(*g.range_ratio, 1.05);
  EXPECT_EQ(g.command, Command::hold);
  EXPECT_EQ(guidance_for(small, 320, 240, p, 3.0).command, Command::forward);  // farther by 50 %
  EXPECT_EQ(guidance_for(small, 320, 240, p, 1.5).command, Command::back);     // nearer by 25 %, small box or not
  g = guidance_for(small, 320, 240, p);  // no range this frame: the box size
  EXPECT_EQ(g.by, GuidanceBasis::size);
  EXPECT_FALSE(g.range_ratio);
  EXPECT_EQ(g.command, Command::forward);
  p.range_setpoint = 0;  // off: the range is ignored
  EXPECT_EQ(guidance_for(small, 320, 240, p, 1.5).by, GuidanceBasis::size);
  EXPECT_THROW(guidance_for(small, 320, 240, p, -1.0), Error);
  p.range_setpoint = -1;
  EXPECT_THROW(guidance_for(small, 320, 240, p), Error);
}

TEST(Pipeline, BadParametersAreClearErrors) {
  auto cpu = open_device(Backend::cpu, 0);
  PipelineParams p;
  p.detect_every = 0;
  EXPECT_THROW(Pipeline(*cpu, p), Error);
  p = PipelineParams{};
  p.wake_frames = 0;
  EXPECT_THROW(Pipeline(*cpu, p), Error);
  p = PipelineParams{};
  p.verify_frames = -1;
  EXPECT_THROW(Pipeline(*cpu, p), Error);
  Pipeline ok(*cpu, PipelineParams{});
  const SyntheticScene scene;
  ok.process(scene.frame(0).view(), 0);
  HostImage other(ImageDesc{100, 80, 3, PixelFormat::u8});
  EXPECT_THROW(ok.process(other.view(), 0.1), Error);
}

INSTANTIATE_TEST_SUITE_P(AllDevices, PipelineOnDevice, testing::ValuesIn(test::device_cases()), test::case_name);

}  // namespace
