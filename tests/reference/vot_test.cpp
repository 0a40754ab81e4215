// The VOT reset-based protocol (aquavis/vot.hpp) on scripted trackers: failures, the 5-frame skip, the
// 10-frame burn-in, robustness and EAO, computed by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "aquavis/error.hpp"
#include "aquavis/vot.hpp"

using namespace aquavis;

namespace {

std::vector<std::optional<Box>> still_truth(std::size_t n) { return std::vector<std::optional<Box>>(n, Box{10, 10, 10, 10}); }

TEST(VotProtocol, APerfectTrackerNeverFailsAndScoresOneAfterTheBurnIn) {
  const auto truth = still_truth(30);
  int inits = 0;
  const auto run = vot::run(truth, [&](std::size_t, const Box&) { ++inits; }, [&](std::size_t i) { return truth[i]; });
  EXPECT_EQ(inits, 1);
  const vot::Scores s = vot::score(run);
  EXPECT_EQ(s.failures, 0);
  EXPECT_EQ(s.frames, 30);
  EXPECT_EQ(s.accuracy_frames, 30 - vot::kBurnIn);
  EXPECT_DOUBLE_EQ(s.accuracy, 1.0);
  EXPECT_TRUE(std::isnan(s.eao)) << "a 30-frame run reaches no fragment length of the EAO interval";
}

TEST(VotProtocol, AFailureRestartsFiveFramesLaterAndLeavesTheBurnInOut) {
  const auto truth = still_truth(40);
  std::vector<std::size_t> inits;
  // Half-overlapping boxes (IoU 1/3), except frame 12 where the box is elsewhere: a failure.
  const Box half{15, 10, 10, 10};
  const auto run = vot::run(truth, [&](std::size_t i, const Box&) { inits.push_back(i); }, [&](std::size_t i) {
    return i == 12 ? std::optional<Box>(Box{100, 100, 5, 5}) : std::optional<Box>(half);
  });
  ASSERT_EQ(inits, (std::vector<std::size_t>{0, 12 + vot::kSkipFrames}));
  EXPECT_EQ(run[12].kind, vot::FrameKind::failure);
  EXPECT_EQ(run[13].kind, vot::FrameKind::skipped);
  EXPECT_EQ(run[17].kind, vot::FrameKind::init);
  const vot::Scores s = vot::score(run);
  EXPECT_EQ(s.failures, 1);
  EXPECT_DOUBLE_EQ(s.robustness, 100.0 / 40);
  // Counted: frames 10, 11 (first run after its burn-in) and 27..39 (the second).
  EXPECT_EQ(s.accuracy_frames, 2 + 13);
  EXPECT_NEAR(s.accuracy, 1.0 / 3, 1e-12);
  // A reported loss is a failure too.
  const auto lost = vot::run(truth, [](std::size_t, const Box&) {}, [](std::size_t i) { return i == 3 ? std::optional<Box>() : std::optional<Box>(Box{10, 10, 10, 10}); });
  EXPECT_EQ(vot::score(lost).failures, 1);
}

TEST(VotProtocol, EaoAveragesFragmentsZeroAfterTheirFailure) {
  // 400 frames; the tracker overlaps 1/3 until frame 200 fails, then 1 until the end.
  const auto truth = still_truth(400);
  const Box half{15, 10, 10, 10};
  const auto run = vot::run(truth, [](std::size_t, const Box&) {}, [&](std::size_t i) {
    if (i == 200) return std::optional<Box>(Box{300, 300, 5, 5});
    return i < 200 ? std::optional<Box>(half) : truth[i];
  });
  const vot::Scores s = vot::score(run);
  ASSERT_EQ(s.failures, 1);
  // Fragment 1 (frames 0..199 at 1/3, then 0) is defined at every length; fragment 2 starts at 205 and
  // has 195 frames: defined up to length 194. Its mean over 1..Ns is 1.
  double sum = 0;
  for (int ns = vot::kEaoLow; ns <= vot::kEaoHigh; ++ns) {
    const double first = (1.0 / 3) * std::min(ns, 199) / ns;
    sum += ns <= 194 ? (first + 1.0) / 2 : first;
  }
  EXPECT_NEAR(s.eao, sum / (vot::kEaoHigh - vot::kEaoLow + 1), 1e-9);
}

TEST(VotProtocol, UnannotatedFramesAreNeitherScoredNorFailures) {
  auto truth = still_truth(20);
  truth[0].reset();
  truth[5].reset();
  std::vector<std::size_t> inits;
  const auto run = vot::run(truth, [&](std::size_t i, const Box&) { inits.push_back(i); },
                            [](std::size_t) { return std::optional<Box>(Box{10, 10, 10, 10}); });
  EXPECT_EQ(inits, std::vector<std::size_t>{1}) << "the first annotated frame starts the run";
  EXPECT_EQ(run[5].kind, vot::FrameKind::unannotated);
  EXPECT_EQ(vot::score(run).failures, 0);
  EXPECT_EQ(vot::score(run).accuracy_frames, 20 - 1 - vot::kBurnIn);  // frame 5 falls in the burn-in
  EXPECT_THROW(vot::run(std::vector<std::optional<Box>>(3), [](std::size_t, const Box&) {}, [](std::size_t) { return std::optional<Box>(); }),
               Error);
}

}  // namespace
