// Stereo calibration on OpenCV's 13 chessboard pairs ($AQUAVIS_DATA/stereo/calibration-chessboard;
// skipped when AQUAVIS_DATA is unset). Acceptance (issue 17): aquavis's reprojection RMS within 10 % of
// OpenCV's stereo_calib sample on the same pairs. The sample's procedure runs here directly with OpenCV,
// on its own image list (stereo_calib.xml) and with its defaults (9 x 6, square 1.0); then the library,
// then the command, whose rig file must hold the library's numbers. Last, the rig rectifies the pairs:
// the board's corners must then lie on the same rows in both images.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "aquavis/device.hpp"
#include "aquavis/rectifier.hpp"
#include "aquavis/stereo_calibration.hpp"
#include "aquavis/stereo_rig.hpp"
#include "cli/command.hpp"

using namespace aquavis;
namespace fs = std::filesystem;

namespace {

fs::path data_dir() {
  const char* root = std::getenv("AQUAVIS_DATA");
  return root ? fs::path(root) / "stereo" / "calibration-chessboard" : fs::path();
}

// OpenCV's samples/cpp/stereo_calib.cpp, its calibration part, as it runs with its defaults.
double sample_rms(const fs::path& dir, int* pairs_used) {
  cv::FileStorage list((dir / "stereo_calib.xml").string(), cv::FileStorage::READ);
  std::vector<std::string> names;
  for (const cv::FileNode& n : list.getFirstTopLevelNode()) names.push_back(std::string(n));
  const cv::Size board(9, 6);
  const float square = 1.0f;
  std::vector<std::vector<cv::Point2f>> points[2];
  cv::Size size;
  for (std::size_t i = 0; i + 1 < names.size(); i += 2) {
    std::vector<cv::Point2f> corners[2];
    int k = 0;
    for (; k < 2; ++k) {
      const cv::Mat img = cv::imread((dir / names[i + std::size_t(k)]).string(), cv::IMREAD_GRAYSCALE);
      if (img.empty()) break;
      if (size.empty()) size = img.size();
      if (img.size() != size) break;
      bool found = false;
      for (int scale = 1; scale <= 2 && !found; ++scale) {
        cv::Mat t = img;
        if (scale > 1) cv::resize(img, t, cv::Size(), scale, scale, cv::INTER_LINEAR_EXACT);
        found = cv::findChessboardCorners(t, board, corners[k], cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
        if (found && scale > 1) cv::Mat(corners[k]) *= 1.0 / scale;
      }
      if (!found) break;
      cv::cornerSubPix(img, corners[k], cv::Size(11, 11), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
    }
    if (k == 2) {
      points[0].push_back(corners[0]);
      points[1].push_back(corners[1]);
    }
  }
  *pairs_used = int(points[0].size());
  std::vector<std::vector<cv::Point3f>> objects(points[0].size());
  for (auto& o : objects)
    for (int y = 0; y < board.height; ++y)
      for (int x = 0; x < board.width; ++x) o.emplace_back(float(x) * square, float(y) * square, 0.0f);
  cv::Mat k[2], d[2], r, t, e, f;
  k[0] = cv::initCameraMatrix2D(objects, points[0], size, 0);
  k[1] = cv::initCameraMatrix2D(objects, points[1], size, 0);
  return cv::stereoCalibrate(objects, points[0], points[1], k[0], d[0], k[1], d[1], size, r, t, e, f,
                             cv::CALIB_FIX_ASPECT_RATIO + cv::CALIB_ZERO_TANGENT_DIST + cv::CALIB_USE_INTRINSIC_GUESS +
                                 cv::CALIB_SAME_FOCAL_LENGTH + cv::CALIB_RATIONAL_MODEL + cv::CALIB_FIX_K3 + cv::CALIB_FIX_K4 +
                                 cv::CALIB_FIX_K5,
                             cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-5));
}

std::vector<std::string> images(const fs::path& dir, const std::string& prefix) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".jpg" && e.path().filename().string().rfind(prefix, 0) == 0) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

class StereoCalibrationData : public test::ScratchDir {};

TEST_F(StereoCalibrationData, RmsWithinTenPercentOfTheOpenCVSample) {
  const fs::path data = data_dir();
  if (data.empty()) GTEST_SKIP() << "AQUAVIS_DATA is not set";
  int sample_pairs = 0;
  const double sample = sample_rms(data, &sample_pairs);

  StereoCalibrationOptions options;
  options.board = parse_board("9x6", 0.025);
  const StereoCalibration lib = calibrate_stereo(images(data, "left"), images(data, "right"), options);
  std::cout << "stereo_calib sample: RMS " << sample << " px on " << sample_pairs << " pairs; aquavis: RMS " << lib.rig.rms
            << " px on " << lib.used << " of " << lib.pairs.size() << " pairs, epipolar error " << lib.epipolar_error << " px\n";
  EXPECT_EQ(lib.used, sample_pairs);
  EXPECT_NEAR(lib.rig.rms, sample, 0.1 * sample);
  EXPECT_LT(lib.rig.rms, 1.0);
  std::cout << "baseline " << rectified_baseline(lib.rig) << " m (25 mm squares), rectified focal length "
            << rectified_focal(lib.rig) << " px\n";

  // The command, on the same pairs (both cameras' images in one folder: patterns).
  const fs::path rig_file = dir / "rig.yaml";
  const auto r = test::run_aquavis("calibrate stereo '" + (data / "left*.jpg").string() + "' '" + (data / "right*.jpg").string() +
                                   "' --board 9x6 --square 0.025 -o " + rig_file.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("reprojection RMS"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("13 used, 0 skipped"), std::string::npos) << r.output;
  const StereoRig rig = read_rig(rig_file.string());
  EXPECT_NEAR(rig.rms, lib.rig.rms, 1e-9);
  EXPECT_EQ(rig.width, 640);
  EXPECT_EQ(rig.height, 480);

  // Rectified with the rig on the CPU backend, corresponding corners share a row.
  auto device = open_device(Backend::cpu);
  Rectifier rect(*device, rig);
  double sum = 0, worst = 0;
  int count = 0;
  const auto left = images(data, "left"), right = images(data, "right");
  for (std::size_t i = 0; i < left.size(); ++i) {
    const cv::Mat l = cv::imread(left[i], cv::IMREAD_GRAYSCALE), rr = cv::imread(right[i], cv::IMREAD_GRAYSCALE);
    const ImageDesc desc{l.cols, l.rows, 1, PixelFormat::u8};
    auto [a, b] = rect.rectify(ConstImageView{l.data, desc, std::size_t(l.step)}, ConstImageView{rr.data, desc, std::size_t(rr.step)});
    std::vector<cv::Point2f> ca, cb;
    const cv::Mat ma(a.desc.height, a.desc.width, CV_8UC1, a.bytes.data()), mb(b.desc.height, b.desc.width, CV_8UC1, b.bytes.data());
    if (!cv::findChessboardCorners(ma, cv::Size(9, 6), ca) || !cv::findChessboardCorners(mb, cv::Size(9, 6), cb)) continue;
    for (auto* c : {&ca, &cb})
      cv::cornerSubPix(c == &ca ? ma : mb, *c, cv::Size(11, 11), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
    for (std::size_t j = 0; j < ca.size(); ++j) {
      const double dy = std::abs(double(ca[j].y) - double(cb[j].y));
      sum += dy;
      worst = std::max(worst, dy);
      ++count;
    }
  }
  ASSERT_GT(count, 9 * 6 * 8) << "the board was found in too few rectified pairs";
  std::cout << "rectified: mean |dy| " << sum / count << " px, worst " << worst << " px over " << count << " corners\n";
  EXPECT_LT(sum / count, 0.5);
}

}  // namespace
