// aquavis run with a stereo source, on pairs the test renders: a textured plane seen by a rectified rig at
// a known disparity, with a textured square moving across it at the same disparity. The JSON lines' range
// and altitude must give f B / d; the source's options, when wrong, must be clear errors before anything
// is written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "command.hpp"
#include "support/backends.hpp"

namespace fs = std::filesystem;

namespace {

using aquavis::test::run_aquavis;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

constexpr int width = 160, height = 120, frames = 14;
constexpr int disparity = 8;                  // px, everywhere: a fronto-parallel plane
constexpr double focal = 100, baseline = 0.1;  // px, m
constexpr double plane_depth = focal * baseline / disparity;  // 1.25 m

// Grey noise smoothed a little: a texture census matches at one disparity only (no period).
cv::Mat texture(int w, int h, int seed, int lo, int hi) {
  cv::Mat m(h, w, CV_8U);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, lo, hi);
  cv::GaussianBlur(m, m, cv::Size(3, 3), 0.8);
  return m;
}

// The left and right views of frame t (1-based): the plane, and from frame 4 a bright square moving
// right 3 px a frame. The right view of a point at disparity d is d px to the left: R(x) = L(x + d).
std::pair<cv::Mat, cv::Mat> stereo_frame(int t) {
  static const cv::Mat plane = texture(width + disparity, height, 1, 40, 160);
  static const cv::Mat target = texture(28, 28, 2, 150, 255);
  cv::Mat world = plane.clone();  // world column u is left column u, right column u - d
  if (t >= 4) target.copyTo(world(cv::Rect(20 + 3 * t, 30, target.cols, target.rows)));
  cv::Mat left, right;
  cv::cvtColor(world(cv::Rect(0, 0, width, height)), left, cv::COLOR_GRAY2BGR);
  cv::cvtColor(world(cv::Rect(disparity, 0, width, height)), right, cv::COLOR_GRAY2BGR);
  return {left, right};
}

void write_pairs(const fs::path& left_dir, const fs::path& right_dir, const fs::path& side_by_side_dir) {
  for (const auto& d : {left_dir, right_dir, side_by_side_dir}) fs::create_directories(d);
  for (int t = 1; t <= frames; ++t) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", t);
    const auto [l, r] = stereo_frame(t);
    cv::imwrite((left_dir / name).string(), l);
    cv::imwrite((right_dir / name).string(), r);
    cv::Mat both;
    cv::hconcat(l, r, both);
    cv::imwrite((side_by_side_dir / name).string(), both);
  }
}

std::vector<nlohmann::json> json_lines(const fs::path& p) {
  std::vector<nlohmann::json> out;
  std::ifstream in(p);
  for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
  return out;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

class RunStereo : public aquavis::test::ScratchDir {
 protected:
  void SetUp() override {
    ScratchDir::SetUp();
    left = dir / "left", right = dir / "right", sbs = dir / "sbs";
    write_pairs(left, right, sbs);
  }
  std::string geometry() const { return " --focal " + std::to_string(focal) + " --baseline " + std::to_string(baseline); }
  fs::path left, right, sbs;
};

// The JSON range object holds a plausible depth near the plane's.
void expect_plane_depth(const nlohmann::json& range, const std::string& what) {
  ASSERT_TRUE(range.is_object()) << what << ": " << range;
  EXPECT_NEAR(range["median"].get<double>(), plane_depth, 0.02 * plane_depth) << what;
  EXPECT_GT(range["samples"].get<int>(), 0) << what;
  EXPECT_GE(range["iqr"].get<double>(), 0) << what;
  EXPECT_GE(range["mad"].get<double>(), 0) << what;
}

TEST_F(RunStereo, TwoFoldersGiveTheAltitudeAndTheTargetsRange) {
  const fs::path json = dir / "run.jsonl";
  const auto r = run_aquavis("run " + left.string() + " --right " + right.string() + geometry() +
                             " --tracker fct -q --backend cpu --json " + json.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "run: stereo source: left " + left.string() + ", right " + right.string())) << r.output;
  EXPECT_TRUE(contains(r.output, "matched 14 pairs, mean stereo ")) << r.output;
  const auto lines = json_lines(json);
  ASSERT_EQ(lines.size(), std::size_t(frames));
  int ranged_regions = 0, ranged_tracks = 0;
  for (const auto& l : lines) {
    const std::string at = "frame " + std::to_string(l["frame"].get<int>());
    expect_plane_depth(l["altitude"], at + " altitude");
    EXPECT_TRUE(l["ms"].contains("stereo")) << at;
    for (const auto& reg : l["regions"]) {
      ASSERT_TRUE(reg.contains("range")) << at;
      expect_plane_depth(reg["range"], at + " region");
      ++ranged_regions;
    }
    if (l["track"].is_object() && l["track"]["state"] != "lost") {
      expect_plane_depth(l["track"]["range"], at + " track");
      ++ranged_tracks;
      EXPECT_EQ(l["guidance"]["by"], "size") << "range_setpoint is off by default";
    }
  }
  EXPECT_GT(ranged_regions, 3) << "the moving square is detected";
  EXPECT_GT(ranged_tracks, 2) << "and tracked";
}

TEST_F(RunStereo, SideBySideFramesMatchLikeTwoFolders) {
  const auto a = run_aquavis("run " + left.string() + " --right " + right.string() + geometry() + " --tracker fct -q --backend cpu --json " +
                             (dir / "a.jsonl").string());
  ASSERT_EQ(a.code, 0) << a.output;
  const auto b = run_aquavis("run " + sbs.string() + " --side-by-side" + geometry() + " --tracker fct -q --backend cpu --json " +
                             (dir / "b.jsonl").string());
  ASSERT_EQ(b.code, 0) << b.output;
  EXPECT_TRUE(contains(b.output, "run: stereo source: side-by-side frames of " + sbs.string())) << b.output;
  const auto la = json_lines(dir / "a.jsonl"), lb = json_lines(dir / "b.jsonl");
  ASSERT_EQ(la.size(), lb.size());
  for (std::size_t i = 0; i < la.size(); ++i) {  // the same halves: the same disparities, boxes and ranges
    EXPECT_EQ(la[i]["altitude"], lb[i]["altitude"]) << i;
    EXPECT_EQ(la[i]["regions"], lb[i]["regions"]) << i;
    EXPECT_EQ(la[i]["track"], lb[i]["track"]) << i;
  }
}

TEST_F(RunStereo, GuidanceHoldsTheRangeSetPointAndMatchingCanBeSparse) {
  const fs::path json = dir / "run.jsonl";
  // The target is at 1.25 m: with a set-point of 1 m it is 25 % too far.
  const auto r = run_aquavis("run " + left.string() + " --right " + right.string() + geometry() +
                             " --tracker fct -q --backend cpu --set guidance.range_setpoint=1 --set stereo.every=2 --json " + json.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "matched 7 pairs")) << r.output;
  const auto lines = json_lines(json);
  ASSERT_EQ(lines.size(), std::size_t(frames));
  int by_range = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto& l = lines[i];
    const bool matched = i % 2 == 0;  // frames 1, 3, 5, ...
    EXPECT_EQ(l.contains("altitude"), matched) << "frame " << i + 1;
    if (!matched) {
      for (const auto& reg : l["regions"]) {
        EXPECT_FALSE(reg.contains("range")) << "frame " << i + 1;
      }
      if (l["track"].is_object()) {
        EXPECT_FALSE(l["track"].contains("range")) << "frame " << i + 1;
      }
    }
    if (!l["guidance"].is_object()) continue;
    if (l["guidance"]["by"] == "range") {
      ++by_range;
      EXPECT_NEAR(l["guidance"]["range_ratio"].get<double>(), plane_depth / 1.0, 0.02 * plane_depth) << "frame " << i + 1;
    } else {
      EXPECT_EQ(l["guidance"]["by"], "size");
      EXPECT_FALSE(l["guidance"].contains("range_ratio"));
    }
  }
  EXPECT_GT(by_range, 2) << "tracked frames steer by the range, also between two matched frames";
}

TEST_F(RunStereo, TheAltitudeIsTheSameOnEveryBackend) {
  std::vector<nlohmann::json> altitudes;  // of the first 3 frames, per backend
  for (const auto& c : aquavis::test::device_cases()) {
    if (c.index != 0) continue;
    const std::string backend(to_string(c.backend));
    const fs::path json = dir / (backend + ".jsonl");
    const auto r = run_aquavis("run " + left.string() + " --right " + right.string() + geometry() + " --frames 3 --tracker fct -q --backend " +
                               backend + " --json " + json.string());
    if (r.code == 4 && !aquavis::test::backend_required(c.backend)) continue;  // this machine lacks the backend
    ASSERT_EQ(r.code, 0) << backend << ": " << r.output;
    nlohmann::json a = nlohmann::json::array();
    for (const auto& l : json_lines(json)) a.push_back(l["altitude"]);
    ASSERT_EQ(a.size(), 3u) << backend;
    expect_plane_depth(a[0], backend);
    altitudes.push_back(a);
  }
  ASSERT_FALSE(altitudes.empty());
  // The matcher's disparities are bit-identical across backends, so are their statistics.
  for (std::size_t i = 1; i < altitudes.size(); ++i) EXPECT_EQ(altitudes[i], altitudes[0]) << "backend " << i;
}

// A rig file (OpenCV's keys) of two identical cameras already side by side: its rectification changes
// no pixel, so the depth is f B / d with the rig's own baseline.
void write_aligned_rig(const fs::path& path, double f, double b, int w, int h) {
  const double cx = (w - 1) / 2.0, cy = (h - 1) / 2.0;
  const cv::Mat k = (cv::Mat_<double>(3, 3) << f, 0, cx, 0, f, cy, 0, 0, 1);
  const cv::Mat eye = cv::Mat::eye(3, 3, CV_64F), no_distortion = cv::Mat::zeros(1, 5, CV_64F);
  cv::FileStorage fs(path.string(), cv::FileStorage::WRITE);
  fs << "image_width" << w << "image_height" << h;
  fs << "M1" << k << "D1" << no_distortion << "M2" << k << "D2" << no_distortion;
  fs << "R" << eye << "T" << (cv::Mat_<double>(3, 1) << -b, 0, 0) << "R1" << eye << "R2" << eye;
  fs << "P1" << (cv::Mat_<double>(3, 4) << f, 0, cx, 0, 0, f, cy, 0, 0, 0, 1, 0);
  fs << "P2" << (cv::Mat_<double>(3, 4) << f, 0, cx, -f * b, 0, f, cy, 0, 0, 0, 1, 0);
  fs << "Q" << (cv::Mat_<double>(4, 4) << 1, 0, 0, -cx, 0, 1, 0, -cy, 0, 0, 0, f, 0, 0, 1 / b, 0);
}

TEST_F(RunStereo, ARigRectifiesThePairsAndGivesQ) {
  const fs::path rig = dir / "rig.yaml", json = dir / "run.jsonl";
  write_aligned_rig(rig, focal, 2 * baseline, width, height);  // twice the baseline: twice as far
  auto r = run_aquavis("run " + left.string() + " --right " + right.string() + " --rig " + rig.string() +
                       " --frames 3 --tracker fct -q --backend cpu --json " + json.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, ", rectified by " + rig.string())) << r.output;
  const auto lines = json_lines(json);
  ASSERT_EQ(lines.size(), 3u);
  for (const auto& l : lines) EXPECT_NEAR(l["altitude"]["median"].get<double>(), 2 * plane_depth, 0.02 * 2 * plane_depth) << l;
  // A rig calibrated at another size does not fit the frames.
  write_aligned_rig(rig, focal, baseline, 2 * width, 2 * height);
  r = run_aquavis("run " + left.string() + " --right " + right.string() + " --rig " + rig.string() + " -q --backend cpu");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "320")) << r.output;
}

TEST_F(RunStereo, BadStereoOptionsAreClearErrorsThatWriteNothing) {
  const fs::path json = dir / "kept.jsonl";
  std::ofstream(json) << "an earlier run's lines\n";
  const std::string base = "run " + left.string() + " -q --backend cpu --json " + json.string();
  struct Case {
    std::string args, message;
    int code;
  };
  const std::vector<Case> cases{
      {" --right " + right.string(), "needs its geometry: --rig RIG.yaml, or --focal PX and --baseline M", 2},
      {" --side-by-side", "--focal PX and --baseline M for pairs that are already rectified", 2},
      {" --right " + right.string() + " --side-by-side" + geometry(), "--right and --side-by-side are two stereo sources", 2},
      {" --right " + right.string() + " --focal 100", "--focal needs --baseline M too", 2},
      {" --right " + right.string() + " --rig " + (dir / "rig.yaml").string() + " --focal 100", "leave out --focal and --baseline", 2},
      {geometry(), "--focal is for a stereo source: give --right RIGHT or --side-by-side", 2},
      {" --rig " + (dir / "rig.yaml").string(), "--rig is for a stereo source", 2},
      {" --right " + right.string() + " --rig " + (dir / "missing.yaml").string(), "missing.yaml", 3},
      {" --right " + right.string() + " --baseline 0" + " --focal 100", "--baseline", 2},
      {" --right " + right.string() + geometry() + " --set stereo.altimeter_region=0.5,0.5,0.6,0.5", "altimeter_region", 2},
  };
  for (const auto& c : cases) {
    const auto r = run_aquavis(base + c.args);
    EXPECT_EQ(r.code, c.code) << c.args << "\n" << r.output;
    EXPECT_TRUE(contains(r.output, c.message)) << c.args << "\n" << r.output;
    EXPECT_EQ(read_file(json), "an earlier run's lines\n") << c.args;
  }
  auto r = run_aquavis("run --side-by-side -q --backend cpu" + geometry());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "the synthetic scene has one camera")) << r.output;
}

TEST_F(RunStereo, PairsThatDoNotFitAreClearErrors) {
  // Side by side with an odd width.
  const fs::path odd = dir / "odd";
  fs::create_directories(odd);
  cv::imwrite((odd / "000001.png").string(), cv::Mat(60, 81, CV_8UC3, cv::Scalar(90, 90, 90)));
  auto r = run_aquavis("run " + odd.string() + " --side-by-side" + geometry() + " -q --backend cpu");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--side-by-side: frame 1 is 81x60")) << r.output;
  EXPECT_TRUE(contains(r.output, "odd width")) << r.output;
  // A right camera of another size.
  const fs::path small = dir / "small";
  fs::create_directories(small);
  cv::imwrite((small / "000001.png").string(), cv::Mat(height / 2, width / 2, CV_8UC3, cv::Scalar(90, 90, 90)));
  r = run_aquavis("run " + left.string() + " --right " + small.string() + geometry() + " -q --backend cpu");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "pair 1: the left frame is 160x120")) << r.output;
  // A right input that ends first: the run stops there, warned, with the pairs it had.
  const fs::path shorter = dir / "shorter";
  fs::create_directories(shorter);
  for (int t = 1; t <= 3; ++t) fs::copy_file(right / (std::string("00000") + char('0' + t) + ".png"), shorter / (std::string("00000") + char('0' + t) + ".png"));
  r = run_aquavis("run " + left.string() + " --right " + shorter.string() + geometry() + " -q --backend cpu --json " + (dir / "s.jsonl").string());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "ended at pair 4, before the left one")) << r.output;
  EXPECT_EQ(json_lines(dir / "s.jsonl").size(), 3u);
}

}  // namespace
