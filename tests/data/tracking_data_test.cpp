// The FCT tracker on the five OTB/VOT sequences of $AQUAVIS_DATA/tracking (skipped when unset): its mean
// success AUC must beat OpenCV's MIL on the same sequences (0.289, shared/data/README.md).
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>

#include "aquavis/io.hpp"
#include "aquavis/otb.hpp"
#include "aquavis/tracker.hpp"
#include "aquavis/tracking_split.hpp"

using namespace aquavis;

namespace {

double mean_auc(const std::filesystem::path& root, const FctParams& params) {
  auto device = open_device(Backend::cpu, 0);
  double sum = 0;
  const char* names[] = {"Crossing", "Dog1", "Jogging-1", "DragonBaby", "bag"};
  for (const char* name : names) {
    const otb::Sequence seq = otb::open_sequence(root / name);
    auto source = io::open_source(seq.root);
    auto tracker = make_fct_tracker(*device, params);
    std::vector<std::optional<Box>> boxes;
    for (std::size_t i = 0; i < seq.truth.size(); ++i) {
      auto frame = source->next();
      if (!frame) break;
      if (i == 0) {
        boxes.push_back(tracker->init(frame->image.view(), *seq.truth[0]).box);
        continue;
      }
      const TrackResult r = tracker->update(frame->image.view());
      boxes.push_back(r.state == TrackState::lost ? std::nullopt : std::optional<Box>(r.box));
    }
    const otb::Scores s = otb::score(boxes, seq.truth);
    std::cout << name << ": AUC " << s.auc << " success rate " << s.success_rate << " P@20 " << s.precision20 << "\n";
    sum += s.auc;
  }
  return sum / 5;
}

TEST(TrackingData, FctBeatsOpenCvMilOnTheFiveSequences) {
  const char* root = std::getenv("AQUAVIS_DATA");
  if (!root) GTEST_SKIP() << "AQUAVIS_DATA is not set";
  const double with_prediction = mean_auc(std::filesystem::path(root) / "tracking", FctParams{});
  std::cout << "mean AUC, FCT + Kalman (defaults): " << with_prediction << "\n";
  RecordProperty("fct_kalman_mean_auc", std::to_string(with_prediction));
  EXPECT_GT(with_prediction, 0.289);
}

// Every sequence of shared/data/tracking is in the fixed split, and every name of the split is a folder there
// (a renamed or added folder would otherwise fall out of both sets silently).
TEST(TrackingData, TheSplitNamesEverySharedSequenceOnce) {
  const char* root = std::getenv("AQUAVIS_DATA");
  if (!root) GTEST_SKIP() << "AQUAVIS_DATA is not set";
  const std::filesystem::path tracking = std::filesystem::path(root) / "tracking";
  int folders = 0;
  for (const auto& e : std::filesystem::directory_iterator(tracking))
    if (e.is_directory()) {
      ++folders;
      EXPECT_TRUE(otb::split_of(e.path().filename().string())) << e.path() << " is in neither set";
    }
  for (const auto& name : otb::split_sequences(otb::Split::all)) EXPECT_TRUE(std::filesystem::is_directory(tracking / name)) << name;
  EXPECT_EQ(folders, 11);
}

}  // namespace
