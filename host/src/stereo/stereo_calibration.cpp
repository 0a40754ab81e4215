// The stereo calibration procedure (docs/calibration.md). Its steps and parameters are those of OpenCV's
// stereo_calib sample on purpose: the acceptance is the sample's RMS on the same pairs
// (tests/data/stereo_calibration_data_test.cpp).
#include "aquavis/stereo_calibration.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <charconv>
#include <cmath>
#include <string>

#include "aquavis/error.hpp"

namespace aquavis {

ChessboardSpec parse_board(const std::string& text, double square) {
  ChessboardSpec b;
  const auto x = text.find_first_of("xX");
  auto parse = [&](std::size_t from, std::size_t to, int& out) {
    const char* first = text.data() + from;
    const char* last = text.data() + to;
    const auto [ptr, ec] = std::from_chars(first, last, out);
    return ec == std::errc() && ptr == last && from < to;
  };
  if (x == std::string::npos || !parse(0, x, b.columns) || !parse(x + 1, text.size(), b.rows) || b.columns < 2 ||
      b.rows < 2 || b.columns > 64 || b.rows > 64)
    throw Error(ErrorKind::invalid_argument,
                "board '" + text + "' is not COLUMNSxROWS of inner corners, each 2 to 64 (e.g. 9x6 for a board of 10 x 7 squares)");
  if (!(square > 0) || !std::isfinite(square))
    throw Error(ErrorKind::invalid_argument, "square size must be a positive length, got " + std::to_string(square));
  b.square = square;
  return b;
}

namespace {

// The sample's corner search: the whole board at scale 1, else at scale 2 (small boards in large
// images), then refined on the original image.
bool find_corners(const cv::Mat& grey, cv::Size board, std::vector<cv::Point2f>& corners) {
  bool found = false;
  for (int scale = 1; scale <= 2 && !found; ++scale) {
    cv::Mat scaled = grey;
    if (scale > 1) cv::resize(grey, scaled, cv::Size(), scale, scale, cv::INTER_LINEAR_EXACT);
    found = cv::findChessboardCorners(scaled, board, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
    if (found && scale > 1)
      for (cv::Point2f& p : corners) p *= 1.0f / float(scale);
  }
  if (!found) return false;
  cv::cornerSubPix(grey, corners, cv::Size(11, 11), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
  return true;
}

template <std::size_t N>
void copy_to(const cv::Mat& m, std::array<double, N>& out) {
  cv::Mat d;
  m.convertTo(d, CV_64F);
  std::copy(d.begin<double>(), d.end<double>(), out.begin());
}

std::vector<double> to_vector(const cv::Mat& m) {
  cv::Mat d;
  m.convertTo(d, CV_64F);
  return {d.begin<double>(), d.end<double>()};
}

}  // namespace

StereoCalibration calibrate_stereo(const std::vector<std::string>& left, const std::vector<std::string>& right,
                                   const StereoCalibrationOptions& options) {
  if (left.size() != right.size())
    throw Error(ErrorKind::invalid_argument, "stereo calibration pairs images: " + std::to_string(left.size()) + " left and " +
                                                 std::to_string(right.size()) + " right images");
  const ChessboardSpec& board = options.board;
  parse_board(std::to_string(board.columns) + "x" + std::to_string(board.rows), board.square);  // the same checks
  const cv::Size pattern(board.columns, board.rows);

  StereoCalibration out;
  std::vector<std::vector<cv::Point2f>> points[2];
  cv::Size size;
  for (std::size_t i = 0; i < left.size(); ++i) {
    CalibrationPair pair{left[i], right[i], false, {}};
    std::vector<cv::Point2f> corners[2];
    for (int k = 0; k < 2 && pair.skipped.empty(); ++k) {
      const std::string& file = k == 0 ? left[i] : right[i];
      const char* side = k == 0 ? "left" : "right";
      cv::Mat grey;
      try {
        grey = cv::imread(file, cv::IMREAD_GRAYSCALE);
      } catch (const cv::Exception& e) {  // a header over OpenCV's size limits, a decoder's assertion
        throw Error(ErrorKind::io, "cannot read " + file + " as an image: " + e.err);
      }
      if (grey.empty()) throw Error(ErrorKind::io, "cannot read " + file + " as an image");
      if (size.empty()) size = grey.size();
      if (grey.size() != size)
        pair.skipped = std::string("the ") + side + " image is " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) +
                       ", the first " + std::to_string(size.width) + "x" + std::to_string(size.height);
      else if (!find_corners(grey, pattern, corners[k]))
        pair.skipped = std::string("no ") + std::to_string(board.columns) + "x" + std::to_string(board.rows) + " board in the " + side + " image";
    }
    if (pair.skipped.empty()) {
      pair.used = true;
      points[0].push_back(std::move(corners[0]));
      points[1].push_back(std::move(corners[1]));
    }
    out.pairs.push_back(std::move(pair));
  }
  out.used = int(points[0].size());
  if (out.used < options.min_pairs)
    throw Error(ErrorKind::invalid_argument, "the whole " + std::to_string(board.columns) + "x" + std::to_string(board.rows) +
                                                 " board was found in both images of " + std::to_string(out.used) + " of " +
                                                 std::to_string(left.size()) + " pairs; calibration needs at least " +
                                                 std::to_string(options.min_pairs));

  std::vector<cv::Point3f> board_points;
  for (int y = 0; y < board.rows; ++y)
    for (int x = 0; x < board.columns; ++x) board_points.emplace_back(float(x * board.square), float(y * board.square), 0.0f);
  const std::vector<std::vector<cv::Point3f>> objects(std::size_t(out.used), board_points);

  cv::Mat k[2], d[2], r, t, e, f;
  for (int c = 0; c < 2; ++c) k[c] = cv::initCameraMatrix2D(objects, points[c], size, 0);
  const int flags = cv::CALIB_FIX_ASPECT_RATIO | cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_USE_INTRINSIC_GUESS |
                    cv::CALIB_SAME_FOCAL_LENGTH | cv::CALIB_RATIONAL_MODEL | cv::CALIB_FIX_K3 | cv::CALIB_FIX_K4 | cv::CALIB_FIX_K5;
  StereoRig& rig = out.rig;
  rig.rms = cv::stereoCalibrate(objects, points[0], points[1], k[0], d[0], k[1], d[1], size, r, t, e, f, flags,
                                cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-5));

  // The sample's quality check: with undistorted points, each point's distance to the epipolar line of
  // its partner, both ways.
  double sum = 0;
  std::size_t count = 0;
  for (int i = 0; i < out.used; ++i) {
    std::vector<cv::Point2f> undistorted[2];
    std::vector<cv::Vec3f> lines[2];
    for (int c = 0; c < 2; ++c) {
      cv::undistortPoints(points[c][std::size_t(i)], undistorted[c], k[c], d[c], cv::noArray(), k[c]);
      cv::computeCorrespondEpilines(undistorted[c], c + 1, f, lines[c]);
    }
    for (std::size_t j = 0; j < undistorted[0].size(); ++j) {
      const cv::Point2f &a = undistorted[0][j], &b = undistorted[1][j];
      sum += std::abs(a.x * lines[1][j][0] + a.y * lines[1][j][1] + lines[1][j][2]) +
             std::abs(b.x * lines[0][j][0] + b.y * lines[0][j][1] + lines[0][j][2]);
      ++count;
    }
  }
  out.epipolar_error = count ? sum / double(count) : 0.0;

  rig.width = size.width;
  rig.height = size.height;
  copy_to(k[0], rig.k1);
  copy_to(k[1], rig.k2);
  rig.d1 = to_vector(d[0]);
  rig.d2 = to_vector(d[1]);
  copy_to(r, rig.r);
  copy_to(t, rig.t);
  rectify_rig(rig, options.alpha);
  return out;
}

}  // namespace aquavis
