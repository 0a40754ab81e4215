// Two Pipelines, and two Trackers, on one device, each driven from its own thread with its own input, give
// frame for frame what each gives alone, on every device, ten runs in a row (issue 18; the thread rules are
// in docs/architecture.md, "Threads"). CI also runs this test under ThreadSanitizer (scripts/sanitize.sh).
// AQUAVIS_CONCURRENCY_RUNS sets the number of runs (default 10): the sanitized builds run fewer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "aquavis/pipeline.hpp"
#include "aquavis/synthetic_scene.hpp"
#include "aquavis/tracker.hpp"
#include "support/backends.hpp"

using namespace aquavis;

namespace {

constexpr int kFrames = 30;  // the fish wakes the pipeline within 15 frames; the rest are tracked

int concurrent_runs() {
  const char* env = std::getenv("AQUAVIS_CONCURRENCY_RUNS");
  const int n = env ? std::atoi(env) : 10;
  return n > 0 ? n : 10;
}

// Two different inputs: the default figure-of-eight and a wandering fish from another seed.
SyntheticScene scene_of(int which) {
  SyntheticSceneParams p;
  p.frames = kFrames;
  if (which == 1) {
    p.seed = 7;
    p.path = FishPath::wander;
  }
  return SyntheticScene(p);
}

// What a frame's result is, compared whole: any difference in any field is a difference.
struct FrameRecord {
  PipelineMode mode = PipelineMode::detect;
  std::vector<Box> region_boxes;
  std::vector<std::int64_t> region_areas;
  bool tracked = false;
  Box box;
  double score = 0;
  TrackState state = TrackState::lost;
  bool guided = false;
  Command command = Command::hold;
  bool operator==(const FrameRecord&) const = default;
};

using Results = std::vector<FrameRecord>;

PipelineParams pipeline_params(int which) {
  PipelineParams p;
  p.tracker = which == 0 ? TrackerKind::fct : TrackerKind::siam;  // two trackers' kernels at once
  return p;
}

Results run_pipeline(Device& device, int which) {
  const SyntheticScene scene = scene_of(which);
  Pipeline pipeline(device, pipeline_params(which));
  Results out;
  for (int i = 0; i < kFrames; ++i) {
    const HostImage frame = scene.frame(i);
    const PipelineFrame r = pipeline.process(frame.view(), i / 15.0);
    FrameRecord rec;
    rec.mode = r.mode;
    for (const auto& region : r.regions) {
      rec.region_boxes.push_back(region.box);
      rec.region_areas.push_back(region.area);
    }
    if (r.track) {
      rec.tracked = true;
      rec.box = r.track->box;
      rec.score = r.track->score;
      rec.state = r.track->state;
    }
    if (r.guidance) {
      rec.guided = true;
      rec.command = r.guidance->command;
    }
    out.push_back(std::move(rec));
  }
  return out;
}

std::unique_ptr<Tracker> make_tracker(Device& device, int which) {
  return which == 0 ? make_fct_tracker(device, FctParams{}) : make_siam_tracker(device, SiamParams{});
}

Results run_tracker(Device& device, int which) {
  const SyntheticScene scene = scene_of(which);
  auto tracker = make_tracker(device, which);
  Results out;
  for (int i = 0; i < kFrames; ++i) {
    const HostImage frame = scene.frame(i);
    const TrackResult r = i == 0 ? tracker->init(frame.view(), scene.target_box(0)) : tracker->update(frame.view());
    FrameRecord rec;
    rec.tracked = true;
    rec.box = r.box;
    rec.score = r.score;
    rec.state = r.state;
    out.push_back(std::move(rec));
  }
  return out;
}

void expect_same_run(const Results& got, const Results& want, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < got.size(); ++i) ASSERT_TRUE(got[i] == want[i]) << what << ": frame " << i << " differs";
}

// Runs job(0) and job(1) at once, each on its own thread, and returns their results. An exception on
// either thread fails the test with its message instead of terminating the process.
std::vector<Results> at_once(const std::function<Results(int)>& job) {
  std::vector<Results> results(2);
  std::vector<std::string> errors(2);
  std::vector<std::thread> threads;
  for (int which = 0; which < 2; ++which)
    threads.emplace_back([&, which] {
      try {
        results[std::size_t(which)] = job(which);
      } catch (const std::exception& e) {
        errors[std::size_t(which)] = e.what();
      }
    });
  for (auto& t : threads) t.join();
  for (int which = 0; which < 2; ++which) EXPECT_EQ(errors[std::size_t(which)], "") << "thread " << which;
  return results;
}

class Concurrency : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }

  // The serial runs first (each job alone), then `concurrent_runs()` concurrent runs that must equal them.
  void expect_concurrent_equals_serial(const std::function<Results(int)>& job, const std::string& what) {
    const std::vector<Results> serial = {job(0), job(1)};
    ASSERT_FALSE(HasFailure());
    for (const Results& r : serial)  // each must reach its tracker, or the trackers' kernels go untested
      ASSERT_GT(std::count_if(r.begin(), r.end(), [](const FrameRecord& f) { return f.tracked; }), kFrames / 2) << what;
    for (int run = 0; run < concurrent_runs(); ++run) {
      const std::vector<Results> both = at_once(job);
      ASSERT_FALSE(HasFailure()) << what << ", run " << run;
      for (int which = 0; which < 2; ++which)
        expect_same_run(both[std::size_t(which)], serial[std::size_t(which)],
                        what + " " + std::to_string(which) + ", concurrent run " + std::to_string(run));
      if (HasFailure()) return;
    }
  }
};

TEST_P(Concurrency, TwoPipelinesOnOneDeviceFromTwoThreadsEqualTheSerialRuns) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  // The inputs must differ, or a mix-up between the two pipelines would go unseen.
  const SyntheticScene a = scene_of(0), b = scene_of(1);
  ASSERT_NE(a.target_box(20), b.target_box(20));
  expect_concurrent_equals_serial([&](int which) { return run_pipeline(*device, which); }, "pipeline");
}

TEST_P(Concurrency, TwoTrackersOnOneDeviceFromTwoThreadsEqualTheSerialRuns) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  expect_concurrent_equals_serial([&](int which) { return run_tracker(*device, which); }, "tracker");
}

INSTANTIATE_TEST_SUITE_P(AllDevices, Concurrency, testing::ValuesIn(test::device_cases()), test::case_name);

}  // namespace
