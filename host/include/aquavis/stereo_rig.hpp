// A calibrated stereo rig: both cameras' intrinsics and distortion, the pose of the right camera in the
// left one's frame, and the rectification (OpenCV's stereoRectify outputs). All matrices are row-major and
// follow OpenCV's conventions, so a rig file is interchangeable with what OpenCV's stereo_calib sample
// writes (docs/calibration.md).
#pragma once
#include <array>
#include <string>
#include <vector>

namespace aquavis {

struct StereoRig {
  int width = 0, height = 0;       // the image size calibrated at; 0 x 0 when the file does not say
  std::array<double, 9> k1{}, k2{};  // camera matrices [fx 0 cx; 0 fy cy; 0 0 1] (OpenCV's M1, M2)
  std::vector<double> d1, d2;        // distortion (k1 k2 p1 p2 [k3 [k4 k5 k6 [s1..s4 [tx ty]]]]): 4, 5, 8, 12 or 14
  std::array<double, 9> r{};         // rotation from the left camera's frame to the right's
  std::array<double, 3> t{};         // translation, left to right, in the board's units (metres for --square in m)
  std::array<double, 9> r1{}, r2{};  // rectifying rotations
  std::array<double, 12> p1{}, p2{}; // projections in the rectified frames (3 x 4)
  std::array<double, 16> q{};        // disparity-to-depth reprojection (4 x 4): [X Y Z W] = Q [x y d 1]
  double rms = 0;                    // stereo calibration's reprojection RMS (px); 0 when unknown
};

// Reads a rig from one file: aquavis's own (what write_rig writes) or OpenCV's YAML / XML forms, through
// cv::FileStorage. Keys, as OpenCV's stereo_calib sample writes them: M1 D1 M2 D2 (intrinsics) and R T R1
// R2 P1 P2 Q (extrinsics); K1 / K2 are accepted for M1 / M2 and a 3-vector R as a Rodrigues vector. The
// image size comes from image_width / image_height or image_size / imageSize ([w, h]); rms from rms. When
// R1 R2 P1 P2 Q are all missing they are computed with cv::stereoRectify (CALIB_ZERO_DISPARITY, alpha 0),
// which needs the image size. Throws Error(io) for a file that is missing or not YAML / XML, and
// Error(invalid_argument) naming the file and the key for a missing or malformed key.
StereoRig read_rig(const std::string& path);
// The same with the keys spread over two files, as the sample writes them (intrinsics.yml, extrinsics.yml).
StereoRig read_rig(const std::string& intrinsics_path, const std::string& extrinsics_path);

// Writes aquavis's form (YAML, or XML / JSON when the path ends in .xml / .json; OpenCV's key names plus
// the image size and rms) atomically: to PATH.partial, then renamed. Throws Error(io) when it cannot.
void write_rig(const std::string& path, const StereoRig& rig);

// Fills r1 r2 p1 p2 q from k1 d1 k2 d2 r t and the image size with cv::stereoRectify (CALIB_ZERO_DISPARITY):
// alpha 0 keeps only valid pixels, 1 keeps every source pixel, -1 is OpenCV's default scaling. Throws
// Error(invalid_argument) when the size is unknown.
void rectify_rig(StereoRig& rig, double alpha = 0);

// The rectified pair's focal length (px, P1's fx) and baseline (the translation's length between the
// rectified cameras, in the units of t: -P2[0][3] / P2[0][0] for a horizontal rig).
double rectified_focal(const StereoRig& rig);
double rectified_baseline(const StereoRig& rig);

}  // namespace aquavis
