// The detect-then-track pipeline on the built-in synthetic scene, on every device: it wakes on the fish,
// tracks it, and every backend reports the CPU backend's modes, regions and boxes (every stage is
// bit-exact with its reference).
#include <gtest/gtest.h>

#include "aquavis/error.hpp"
#include "aquavis/pipeline.hpp"
#include "aquavis/synthetic_scene.hpp"
#include "support/backends.hpp"

using namespace aquavis;

namespace {

class PipelineOnDevice : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(PipelineOnDevice, WakesOnTheFishAndTracksItWithTheCpuBackendsResults) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  auto cpu = open_device(Backend::cpu, 0);
  const SyntheticScene scene;
  Pipeline pipeline(*device, PipelineParams{});
  Pipeline reference(*cpu, PipelineParams{});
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
      if (got.track->state != TrackState::lost) ++tracked, iou_sum += iou(got.track->box, scene.target_box(i));
    }
  }
  EXPECT_GE(woke_at, 0) << "the pipeline never woke";
  EXPECT_LT(woke_at, 15);
  ASSERT_GT(tracked, 20);
  EXPECT_GT(iou_sum / tracked, 0.3) << "mean IoU of the tracked frames with the fish";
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
