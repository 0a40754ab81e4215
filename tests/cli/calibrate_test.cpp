// `aquavis calibrate stereo`: a synthetic rig's chessboard pairs (rendered here, so the test needs no
// data) calibrate back to the rig; bad boards, unpaired folders and boards that are not found are clear
// errors with exit 2, a missing folder exit 3.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "aquavis/stereo_rig.hpp"
#include "cli/command.hpp"

using namespace aquavis;
namespace fs = std::filesystem;

namespace {

constexpr double square = 0.025;
const cv::Size inner(9, 6);
const cv::Matx33d camera(500, 0, 320, 0, 500, 240, 0, 0, 1);

// One view of the board from a camera at pose (rvec, tvec): white margin, 10 x 7 squares, antialiased.
cv::Mat render(const cv::Vec3d& rvec, const cv::Vec3d& tvec) {
  cv::Mat img(480, 640, CV_8UC1, cv::Scalar(90));
  auto quad = [&](double x0, double y0, double x1, double y1, int value) {
    const std::vector<cv::Point3d> corners = {{x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0}};
    std::vector<cv::Point2d> px;
    cv::projectPoints(corners, rvec, tvec, camera, cv::noArray(), px);
    std::vector<cv::Point> fixed;  // 4 fractional bits
    for (const auto& p : px) fixed.emplace_back(int(std::lround(p.x * 16)), int(std::lround(p.y * 16)));
    cv::fillConvexPoly(img, fixed, cv::Scalar(value), cv::LINE_AA, 4);
  };
  quad(-2 * square, -2 * square, (inner.width + 1) * square, (inner.height + 1) * square, 235);
  for (int j = -1; j < inner.height; ++j)
    for (int i = -1; i < inner.width; ++i)
      if ((i + j) % 2 == 0) quad(i * square, j * square, (i + 1) * square, (j + 1) * square, 25);
  cv::GaussianBlur(img, img, cv::Size(3, 3), 0.7);
  return img;
}

// Pairs of a rig whose right camera sits 10 cm to the right of the left one (T = (-0.1, 0, 0)).
void write_pairs(const fs::path& left, const fs::path& right, int count) {
  fs::create_directories(left);
  fs::create_directories(right);
  const cv::Vec3d centre((inner.width - 1) * square / 2, (inner.height - 1) * square / 2, 0);
  for (int n = 0; n < count; ++n) {
    const cv::Vec3d rot(0.35 * std::sin(1.3 * n), 0.35 * std::cos(0.9 * n + 0.4), 0.15 * std::sin(2.1 * n));
    cv::Matx33d r;
    cv::Rodrigues(rot, r);
    const cv::Vec3d where(0.05 + 0.04 * std::sin(0.7 * n), 0.03 * std::cos(1.1 * n), 0.65 + 0.08 * std::sin(0.5 * n));
    const cv::Vec3d tvec = where - r * centre;
    char name[32];
    std::snprintf(name, sizeof name, "%02d.png", n);
    cv::imwrite((left / name).string(), render(rot, tvec));
    cv::imwrite((right / name).string(), render(rot, tvec + cv::Vec3d(-0.1, 0, 0)));
  }
}

class CalibrateCommand : public test::ScratchDir {};

TEST_F(CalibrateCommand, SyntheticRigCalibratesBack) {
  write_pairs(dir / "L", dir / "R", 10);
  const auto r = test::run_aquavis("calibrate stereo " + (dir / "L").string() + " " + (dir / "R").string() +
                                   " --board 9x6 --square 0.025 -o " + (dir / "rig.yaml").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("10 used, 0 skipped"), std::string::npos) << r.output;
  const StereoRig rig = read_rig((dir / "rig.yaml").string());
  EXPECT_LT(rig.rms, 0.3);
  EXPECT_NEAR(rig.t[0], -0.1, 0.003) << "baseline (m)";
  EXPECT_NEAR(rig.k1[0], 500, 10);
  EXPECT_NEAR(rectified_baseline(rig), 0.1, 0.003);
  EXPECT_EQ(rig.width, 640);
}

TEST_F(CalibrateCommand, BadBoardsAndPairsAreClearErrors) {
  write_pairs(dir / "L", dir / "R", 3);
  const std::string lr = (dir / "L").string() + " " + (dir / "R").string();
  const std::string out = " -o " + (dir / "rig.yaml").string();
  for (const char* board : {"9by6", "9x", "1x6", "9x6x1", "0x0"}) {
    const auto r = test::run_aquavis("calibrate stereo " + lr + " --board " + board + out);
    EXPECT_EQ(r.code, 2) << board << ": " << r.output;
    EXPECT_NE(r.output.find("board"), std::string::npos) << r.output;
  }
  for (const char* size : {"0", "-0.02", "abc"}) {
    const auto r = test::run_aquavis("calibrate stereo " + lr + " --square " + size + out);
    EXPECT_EQ(r.code, 2) << size << ": " << r.output;
  }
  // The board is 9 x 6: asking for 7 x 5 finds it in none of the pairs (findChessboardCorners wants the
  // exact count), and fewer pairs than --min-pairs is refused, naming the count.
  auto r = test::run_aquavis("calibrate stereo " + lr + " --board 7x5" + out);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("0 of 3 pairs"), std::string::npos) << r.output;
  r = test::run_aquavis("calibrate stereo " + lr + " --min-pairs 4" + out);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("3 of 3 pairs"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "rig.yaml"));
  // Unequal counts, the same folder twice, a missing folder.
  fs::remove(dir / "R" / "02.png");
  r = test::run_aquavis("calibrate stereo " + lr + out);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("LEFT has 3 images and RIGHT 2"), std::string::npos) << r.output;
  r = test::run_aquavis("calibrate stereo " + (dir / "L").string() + " " + (dir / "L").string() + out);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("same images"), std::string::npos) << r.output;
  r = test::run_aquavis("calibrate stereo " + (dir / "none").string() + " " + (dir / "R").string() + out);
  EXPECT_EQ(r.code, 3) << r.output;
  // A pattern that matches nothing.
  r = test::run_aquavis("calibrate stereo '" + (dir / "L" / "left*.png").string() + "' " + (dir / "R").string() + out);
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("no images"), std::string::npos) << r.output;
}

}  // namespace
