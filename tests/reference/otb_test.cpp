// OTB / VOT ground truth and the OTB scores, on files and boxes the test writes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "aquavis/error.hpp"
#include "aquavis/otb.hpp"
#include "aquavis/tracking_split.hpp"

using namespace aquavis;
namespace fs = std::filesystem;

namespace {

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("aquavis_otb_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

TEST(OtbGroundTruth, AnySeparatorWithOrWithoutAFinalNewlineAndNaNRows) {
  const auto rows = otb::read_groundtruth(write("mixed.txt", "11,21,30,40\r\n12\t22\t30\t40\n13 22  30 40\nNaN,NaN,NaN,NaN\n14,23,30,40"));
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(*rows[0], (Box{10, 20, 30, 40}));  // 1-based file, 0-based boxes
  EXPECT_EQ(*rows[1], (Box{11, 21, 30, 40}));
  EXPECT_EQ(*rows[2], (Box{12, 21, 30, 40}));
  EXPECT_FALSE(rows[3]);
  EXPECT_EQ(*rows[4], (Box{13, 22, 30, 40}));
}

TEST(OtbGroundTruth, VotPolygonsBecomeAxisAlignedBoxes) {
  const auto rows = otb::read_groundtruth(write("vot.txt", "11,31,51,21,61,41,21,51\n"));
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(*rows[0], (Box{10, 20, 50, 30}));
}

TEST(OtbGroundTruth, BadFilesAreClearErrors) {
  EXPECT_THROW(otb::read_groundtruth(write("bad.txt", "1,2,3\n")), Error);
  EXPECT_THROW(otb::read_groundtruth(write("word.txt", "1,2,x,4\n")), Error);
  EXPECT_THROW(otb::read_groundtruth(write("empty.txt", "")), Error);
  EXPECT_THROW(otb::read_groundtruth("/nonexistent/groundtruth.txt"), Error);
}

TEST(OtbScores, SuccessPrecisionAndLostFrames) {
  const Box b{0, 0, 10, 10};
  std::vector<std::optional<Box>> truth{b, b, b, b, std::nullopt};
  // Frame 0 is the initial box (not scored); frame 1 exact, frame 2 shifted by 5 (IoU 1/3, error 5),
  // frame 3 lost, frame 4 unannotated.
  std::vector<std::optional<Box>> boxes{b, b, Box{5, 0, 10, 10}, std::nullopt, b};
  const otb::Scores s = otb::score(boxes, truth);
  EXPECT_EQ(s.frames, 3);
  EXPECT_DOUBLE_EQ(s.success_rate, 1.0 / 3);
  EXPECT_DOUBLE_EQ(s.precision20, 2.0 / 3);
  EXPECT_DOUBLE_EQ(s.success[0], 2.0 / 3);  // IoU > 0: the exact and the shifted box
  EXPECT_DOUBLE_EQ(s.mean_centre_error, 2.5);
  // AUC = mean over thresholds 0, 0.05, ..., 1 of the success: thresholds below 1/3 count 2 frames,
  // those from 1/3 to below 1 count 1, threshold 1 counts none (IoU > 1 never holds).
  EXPECT_NEAR(s.auc, (7 * 2.0 / 3 + 13 * 1.0 / 3 + 0) / 21, 1e-12);
}

}  // namespace

TEST(TrackingSplit, ElevenSequencesOnceEachSixTuningFiveValidation) {
  using aquavis::otb::Split;
  const auto tuning = aquavis::otb::split_sequences(Split::tuning), validation = aquavis::otb::split_sequences(Split::validation);
  EXPECT_EQ(tuning, (std::vector<std::string>{"Crossing", "Dog1", "Jogging-1", "DragonBaby", "bag", "MountainBike6"}));
  EXPECT_EQ(validation, (std::vector<std::string>{"Girl", "Deer", "Surfer", "Surfing06", "wakeboard7"}));
  EXPECT_EQ(aquavis::otb::split_sequences(Split::all).size(), 11u);
  for (const auto& n : tuning) EXPECT_EQ(aquavis::otb::split_of(n), Split::tuning) << n;
  for (const auto& n : validation) EXPECT_EQ(aquavis::otb::split_of(n), Split::validation) << n;
  EXPECT_FALSE(aquavis::otb::split_of("crossing")) << "matched exactly, as the folders are spelled";
  EXPECT_FALSE(aquavis::otb::split_of("fish"));
  EXPECT_EQ(aquavis::otb::parse_split("validation"), Split::validation);
  EXPECT_EQ(aquavis::otb::parse_split("all"), Split::all);
  EXPECT_FALSE(aquavis::otb::parse_split("test"));
  EXPECT_STREQ(aquavis::otb::to_string(Split::tuning), "tuning");
}

TEST(TrackingSplit, SpreadOfPerSequenceValues) {
  const auto s = aquavis::otb::spread({0.2, 0.4, 0.6, 0.8});
  EXPECT_EQ(s.n, 4u);
  EXPECT_DOUBLE_EQ(s.mean, 0.5);
  EXPECT_DOUBLE_EQ(s.min, 0.2);
  EXPECT_DOUBLE_EQ(s.max, 0.8);
  EXPECT_NEAR(s.stddev, std::sqrt(0.05), 1e-12);  // population: (0.09 + 0.01 + 0.01 + 0.09) / 4
  const auto one = aquavis::otb::spread({0.3});
  EXPECT_DOUBLE_EQ(one.stddev, 0.0);
  EXPECT_EQ(aquavis::otb::spread({}).n, 0u);
}
