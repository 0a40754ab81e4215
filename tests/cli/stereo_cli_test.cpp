// `aquavis stereo` and `aquavis eval stereo` as a user runs them: a synthetic rectified pair with a known
// shift, the 16-bit disparity PNG (disparity x 16, 0 = none) it writes, the same bytes from every backend,
// folders of pairs, a scene in Middlebury's layout scored, and the errors of bad input.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "command.hpp"
#include "support/backends.hpp"

namespace fs = std::filesystem;
using aquavis::test::run_aquavis;

namespace {

constexpr int kShift = 6;

class StereoCli : public aquavis::test::ScratchDir {
 protected:
  // left(x) = T(x), right(x) = T(x + kShift) over a blocky random texture: disparity kShift everywhere
  // the right view sees.
  void write_pair(const fs::path& left, const fs::path& right, int w, int h, std::uint32_t seed) {
    std::mt19937 rng(seed);
    cv::Mat coarse(h / 2 + 1, (w + kShift) / 2 + 1, CV_8UC3);
    for (int y = 0; y < coarse.rows; ++y)
      for (int x = 0; x < coarse.cols; ++x) coarse.at<cv::Vec3b>(y, x) = cv::Vec3b(std::uint8_t(rng()), std::uint8_t(rng()), std::uint8_t(rng()));
    cv::Mat wide(h, w + kShift, CV_8UC3);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w + kShift; ++x) wide.at<cv::Vec3b>(y, x) = coarse.at<cv::Vec3b>(y / 2, x / 2);
    ASSERT_TRUE(cv::imwrite(left.string(), wide(cv::Rect(0, 0, w, h))));
    ASSERT_TRUE(cv::imwrite(right.string(), wide(cv::Rect(kShift, 0, w, h))));
  }
};

// Share of pixels (right of the band no right pixel sees) within half a pixel of the shift.
double share_at_shift(const cv::Mat& png) {
  int near = 0, total = 0;
  for (int y = 0; y < png.rows; ++y)
    for (int x = kShift; x < png.cols; ++x) {
      ++total;
      near += std::abs(int(png.at<std::uint16_t>(y, x)) - 16 * kShift) <= 8;
    }
  return double(near) / double(total);
}

TEST_F(StereoCli, OnePairGivesASixteenBitDisparityPngIdenticalOnEveryBackend) {
  write_pair(dir / "l.png", dir / "r.png", 96, 64, 5);
  std::vector<cv::Mat> outputs;
  for (const auto& c : aquavis::test::device_cases()) {
    if (c.index != 0) continue;
    const std::string backend(to_string(c.backend));
    const fs::path out = dir / ("d_" + backend + ".png");
    const auto r = run_aquavis("stereo " + (dir / "l.png").string() + " " + (dir / "r.png").string() + " --disparity " + out.string() +
                               " --max-disparity 15 --backend " + backend + " --quiet");
    if (r.code == 4 && !aquavis::test::backend_required(c.backend)) continue;  // this machine lacks the backend
    ASSERT_EQ(r.code, 0) << backend << ": " << r.output;
    const cv::Mat png = cv::imread(out.string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(png.type(), CV_16UC1) << backend;
    ASSERT_EQ(png.cols, 96);
    EXPECT_GT(share_at_shift(png), 0.95) << backend;
    outputs.push_back(png);
  }
  ASSERT_FALSE(outputs.empty());
  for (std::size_t i = 1; i < outputs.size(); ++i) EXPECT_EQ(cv::countNonZero(outputs[i] != outputs[0]), 0) << "backend " << i;
}

TEST_F(StereoCli, FoldersArePairedInNameOrder) {
  fs::create_directories(dir / "L");
  fs::create_directories(dir / "R");
  write_pair(dir / "L" / "a.png", dir / "R" / "a.png", 64, 40, 1);
  write_pair(dir / "L" / "b.png", dir / "R" / "b.png", 64, 40, 2);
  const auto r = run_aquavis("stereo " + (dir / "L").string() + " " + (dir / "R").string() + " --disparity " + (dir / "out").string() +
                             " --max-disparity 15 --backend cpu --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* name : {"a.png", "b.png"}) {
    const cv::Mat png = cv::imread((dir / "out" / name).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(png.empty()) << name;
    EXPECT_GT(share_at_shift(png), 0.9) << name;
  }
}

TEST_F(StereoCli, BadInputIsAClearErrorAndWritesNothing) {
  write_pair(dir / "l.png", dir / "r.png", 48, 32, 3);
  cv::imwrite((dir / "small.png").string(), cv::Mat(16, 16, CV_8UC3, cv::Scalar(1, 2, 3)));
  const std::string pair = (dir / "l.png").string() + " " + (dir / "r.png").string();
  const fs::path out = dir / "d.png";
  struct Case {
    std::string args;
    int code;
    const char* says;
  };
  const Case cases[] = {
      {(dir / "l.png").string() + " " + (dir / "none.png").string() + " --disparity " + out.string(), 3, "none.png"},
      {pair + " --disparity " + out.string() + " --max-disparity 400", 2, "--max-disparity"},
      {pair + " --disparity " + out.string() + " --min-disparity 10 --max-disparity 5", 2, "--max-disparity"},
      {pair + " --disparity " + out.string() + " --cloud " + (dir / "c.ply").string(), 2, "--rig"},
      {pair + " --disparity " + (dir / "d.tif").string(), 2, ".png"},
      {pair + " --disparity " + (dir / "no" / "d.png").string(), 3, "no folder"},
      {(dir / "l.png").string() + " " + (dir / "small.png").string() + " --disparity " + out.string(), 2, "differ in size"},
      {pair + " --disparity " + out.string() + " --set stereo.p1=500", 2, "p1"},
      {pair + " --disparity " + out.string() + " --roi 0,0,0,5", 2, "--roi"},
  };
  for (const Case& c : cases) {
    const auto r = run_aquavis("stereo " + c.args + " --backend cpu --quiet");
    EXPECT_EQ(r.code, c.code) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
}

TEST_F(StereoCli, EvalScoresASceneInMiddleburysLayout) {
  // A 2006-layout scene (view1/view5, disp1 at x3): the ground truth is the shift.
  const fs::path scene = dir / "Synthetic";
  fs::create_directories(scene);
  write_pair(scene / "view1.png", scene / "view5.png", 96, 64, 9);
  cv::imwrite((scene / "disp1.png").string(), cv::Mat(64, 96, CV_8U, cv::Scalar(3 * kShift)));
  const fs::path json = dir / "e.json";
  const auto r = run_aquavis("eval stereo " + scene.string() + " --anchors --backend cpu --runs 1 -q --json " + json.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream f(json);
  const auto j = nlohmann::json::parse(f);
  const auto& ours = j.at("scenes").at(0).at("methods").at("aquavis");
  EXPECT_EQ(j.at("scenes").at(0).at("num_disparities"), 16);
  // Every pixel right of the left band (6 of 96 columns) within 2 px: bad-2 below 10 %.
  EXPECT_LT(ours.at("bad2_anchor").get<double>(), 10.0) << r.output;
  EXPECT_GT(ours.at("density").get<double>(), 80.0);
  for (const char* anchor : {"SGBM", "SGBM_3WAY", "HH4", "BM"}) EXPECT_TRUE(j.at("scenes").at(0).at("methods").contains(anchor)) << anchor;
  EXPECT_NE(r.output.find("scenes more than 1 point worse than SGBM_3WAY"), std::string::npos) << r.output;
}

TEST_F(StereoCli, EvalRefusesAFolderWithoutAScene) {
  fs::create_directories(dir / "empty");
  const auto r = run_aquavis("eval stereo " + (dir / "empty").string() + " --backend cpu -q");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("no known layout"), std::string::npos) << r.output;
}

}  // namespace
