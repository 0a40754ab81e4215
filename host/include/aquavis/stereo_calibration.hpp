// Stereo calibration from chessboard pairs, by the procedure of OpenCV's samples/cpp/stereo_calib.cpp:
// corners (findChessboardCorners at scale 1, then 2; cornerSubPix 11 x 11), initCameraMatrix2D guesses,
// cv::stereoCalibrate with the sample's flags, then cv::stereoRectify (CALIB_ZERO_DISPARITY).
#pragma once
#include <string>
#include <vector>

#include "aquavis/stereo_rig.hpp"

namespace aquavis {

struct ChessboardSpec {
  int columns = 9, rows = 6;  // inner corners along a row and down a column
  double square = 0.025;      // the side of a square, in the units T and Q will be in (metres here)
};

// Parses "9x6" (inner corners, columns x rows, each 2..64). Throws Error(invalid_argument) naming the text.
ChessboardSpec parse_board(const std::string& text, double square);

struct StereoCalibrationOptions {
  ChessboardSpec board;
  double alpha = 0;   // stereoRectify's free scaling: 0 keeps only valid pixels (the sample uses 1)
  int min_pairs = 3;  // fewer pairs with corners in both images is an error
};

struct CalibrationPair {
  std::string left, right;
  bool used = false;
  std::string skipped;  // why not used: "no corners in the left image", ...
};

struct StereoCalibration {
  StereoRig rig;                      // rms set; r1 .. q from stereoRectify
  std::vector<CalibrationPair> pairs;  // every pair given, in order
  int used = 0;
  double epipolar_error = 0;  // the sample's check: mean distance (px) of the points to their epipolar lines
};

// Calibrates from the pairs left[i], right[i] (image files, read as grey; all the size of the first).
// Throws Error(invalid_argument) for lists of different lengths, a bad board, or fewer than min_pairs
// pairs with the whole board found in both images (the message says how many were found), and Error(io)
// for a file that cannot be read as an image.
StereoCalibration calibrate_stereo(const std::vector<std::string>& left, const std::vector<std::string>& right,
                                   const StereoCalibrationOptions& options);

}  // namespace aquavis
