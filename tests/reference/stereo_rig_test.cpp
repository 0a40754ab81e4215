// Rig files: aquavis's own written and read back exactly, OpenCV's stereo_calib output (one file or its
// two) read, the rectification computed when a file has none, and bad files as errors that name the file
// and the key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "aquavis/config.hpp"
#include "aquavis/error.hpp"
#include "aquavis/stereo_calibration.hpp"
#include "aquavis/stereo_rig.hpp"

using namespace aquavis;
namespace fs = std::filesystem;

namespace {

class RigFile : public testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("aquavis_rig_" + std::to_string(::getpid()) + "_" +
                                       testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string path(const char* name) const { return (dir / name).string(); }
  fs::path dir;
};

StereoRig sample_rig() {
  StereoRig rig;
  rig.width = 640;
  rig.height = 480;
  rig.k1 = {535.9, 0, 342.3, 0, 535.9, 235.6, 0, 0, 1};
  rig.k2 = {535.9, 0, 334.1, 0, 535.9, 242.3, 0, 0, 1};
  rig.d1 = {-0.26, -0.04, 0, 0, 0.24, 0, 0, 0.1};
  rig.d2 = {-0.25, -0.03, 0, 0, 0.2, 0, 0, 0.05};
  cv::Mat r;
  cv::Rodrigues(cv::Vec3d(0.003, 0.01, -0.002), r);
  std::copy(r.begin<double>(), r.end<double>(), rig.r.begin());
  rig.t = {-0.0333, 0.0004, 0.0001};
  rig.rms = 0.39123456789;
  rectify_rig(rig, 0);
  return rig;
}

void expect_same(const StereoRig& a, const StereoRig& b) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.k1, b.k1);
  EXPECT_EQ(a.k2, b.k2);
  EXPECT_EQ(a.d1, b.d1);
  EXPECT_EQ(a.d2, b.d2);
  EXPECT_EQ(a.r, b.r);
  EXPECT_EQ(a.t, b.t);
  EXPECT_EQ(a.r1, b.r1);
  EXPECT_EQ(a.r2, b.r2);
  EXPECT_EQ(a.p1, b.p1);
  EXPECT_EQ(a.p2, b.p2);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.rms, b.rms);
}

cv::Mat mat(const double* d, int rows, int cols) { return cv::Mat(rows, cols, CV_64F, const_cast<double*>(d)).clone(); }

// What OpenCV's stereo_calib sample writes: intrinsics (M1 D1 M2 D2) and extrinsics (R T R1 R2 P1 P2 Q),
// no image size, no rms.
void write_sample_files(const StereoRig& rig, const std::string& intrinsics, const std::string& extrinsics) {
  cv::FileStorage fs(intrinsics, cv::FileStorage::WRITE);
  fs << "M1" << mat(rig.k1.data(), 3, 3) << "D1" << cv::Mat(rig.d1, true).reshape(1, 1) << "M2" << mat(rig.k2.data(), 3, 3) << "D2"
     << cv::Mat(rig.d2, true).reshape(1, 1);
  fs.release();
  fs.open(extrinsics, cv::FileStorage::WRITE);
  fs << "R" << mat(rig.r.data(), 3, 3) << "T" << mat(rig.t.data(), 3, 1) << "R1" << mat(rig.r1.data(), 3, 3) << "R2"
     << mat(rig.r2.data(), 3, 3) << "P1" << mat(rig.p1.data(), 3, 4) << "P2" << mat(rig.p2.data(), 3, 4) << "Q" << mat(rig.q.data(), 4, 4);
  fs.release();
}

TEST_F(RigFile, AquavisRigRoundTripsExactlyInYamlXmlAndJson) {
  const StereoRig rig = sample_rig();
  for (const char* name : {"rig.yaml", "rig.yml", "rig.xml", "rig.json"}) {
    SCOPED_TRACE(name);
    write_rig(path(name), rig);
    EXPECT_FALSE(fs::exists(path(name) + std::string(".partial")));
    expect_same(read_rig(path(name)), rig);
  }
  // What write_rig writes is readable by OpenCV under the sample's key names.
  cv::FileStorage fs(path("rig.yaml"), cv::FileStorage::READ);
  cv::Mat q;
  fs["Q"] >> q;
  EXPECT_EQ(q.rows, 4);
  EXPECT_EQ(int(fs["image_width"]), 640);
}

TEST_F(RigFile, ReadsOpenCVSampleFilesOneOrTwo) {
  const StereoRig rig = sample_rig();
  write_sample_files(rig, path("intrinsics.yml"), path("extrinsics.yml"));
  StereoRig got = read_rig(path("intrinsics.yml"), path("extrinsics.yml"));
  EXPECT_EQ(got.width, 0);  // the sample does not write the size
  got.width = rig.width;
  got.height = rig.height;
  got.rms = rig.rms;
  expect_same(got, rig);
  // All keys in one XML file, with K1 / K2 for M1 / M2 and the size.
  cv::FileStorage fs(path("all.xml"), cv::FileStorage::WRITE);
  fs << "image_width" << 640 << "image_height" << 480;
  fs << "K1" << mat(rig.k1.data(), 3, 3) << "D1" << cv::Mat(rig.d1, true) << "K2" << mat(rig.k2.data(), 3, 3) << "D2" << cv::Mat(rig.d2, true);
  fs << "R" << mat(rig.r.data(), 3, 3) << "T" << mat(rig.t.data(), 3, 1) << "R1" << mat(rig.r1.data(), 3, 3) << "R2"
     << mat(rig.r2.data(), 3, 3) << "P1" << mat(rig.p1.data(), 3, 4) << "P2" << mat(rig.p2.data(), 3, 4) << "Q" << mat(rig.q.data(), 4, 4);
  fs.release();
  got = read_rig(path("all.xml"));
  got.rms = rig.rms;
  expect_same(got, rig);
}

TEST_F(RigFile, ComputesTheRectificationWhenMissing) {
  const StereoRig rig = sample_rig();
  cv::FileStorage fs(path("calib.yaml"), cv::FileStorage::WRITE);
  fs << "image_size" << std::vector<int>{640, 480};
  fs << "M1" << mat(rig.k1.data(), 3, 3) << "D1" << cv::Mat(rig.d1, true) << "M2" << mat(rig.k2.data(), 3, 3) << "D2" << cv::Mat(rig.d2, true);
  cv::Mat rvec;
  cv::Rodrigues(mat(rig.r.data(), 3, 3), rvec);
  fs << "R" << rvec << "T" << mat(rig.t.data(), 3, 1);  // R as a Rodrigues vector
  fs.release();
  const StereoRig got = read_rig(path("calib.yaml"));
  EXPECT_EQ(got.width, 640);
  for (std::size_t i = 0; i < 9; ++i) EXPECT_NEAR(got.r[i], rig.r[i], 1e-12);
  for (std::size_t i = 0; i < 12; ++i) EXPECT_NEAR(got.p2[i], rig.p2[i], 1e-6 * std::max(1.0, std::abs(rig.p2[i])));
  for (std::size_t i = 0; i < 16; ++i) EXPECT_NEAR(got.q[i], rig.q[i], 1e-6 * std::max(1.0, std::abs(rig.q[i])));
  EXPECT_NEAR(rectified_baseline(got), std::sqrt(0.0333 * 0.0333 + 0.0004 * 0.0004 + 0.0001 * 0.0001), 1e-9);
}

void expect_error(const std::function<void()>& read, ErrorKind kind, std::initializer_list<const char*> words) {
  try {
    read();
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    for (const char* w : words) EXPECT_NE(std::string(e.what()).find(w), std::string::npos) << "'" << w << "' not in: " << e.what();
  }
}

TEST_F(RigFile, BadFilesAreErrorsNamingFileAndKey) {
  const StereoRig rig = sample_rig();
  expect_error([&] { read_rig(path("none.yaml")); }, ErrorKind::io, {"none.yaml", "no such file"});
  std::ofstream(path("garbage.yaml")) << "{{{ this is : not [ yaml\n";
  expect_error([&] { read_rig(path("garbage.yaml")); }, ErrorKind::io, {"garbage.yaml"});
  write_sample_files(rig, path("intrinsics.yml"), path("extrinsics.yml"));
  // The intrinsics alone lack R.
  expect_error([&] { read_rig(path("intrinsics.yml")); }, ErrorKind::invalid_argument, {"intrinsics.yml", "key R "});
  // The extrinsics alone lack M1.
  expect_error([&] { read_rig(path("extrinsics.yml")); }, ErrorKind::invalid_argument, {"extrinsics.yml", "M1"});
  // Only part of the rectification.
  cv::FileStorage fs(path("partial.yaml"), cv::FileStorage::WRITE);
  fs << "M1" << mat(rig.k1.data(), 3, 3) << "D1" << cv::Mat(rig.d1, true) << "M2" << mat(rig.k2.data(), 3, 3) << "D2" << cv::Mat(rig.d2, true);
  fs << "R" << mat(rig.r.data(), 3, 3) << "T" << mat(rig.t.data(), 3, 1) << "R1" << mat(rig.r1.data(), 3, 3);
  fs.release();
  expect_error([&] { read_rig(path("partial.yaml")); }, ErrorKind::invalid_argument, {"partial.yaml", "R2"});
  // No rectification and no size to compute it with.
  fs.open(path("nosize.yaml"), cv::FileStorage::WRITE);
  fs << "M1" << mat(rig.k1.data(), 3, 3) << "D1" << cv::Mat(rig.d1, true) << "M2" << mat(rig.k2.data(), 3, 3) << "D2" << cv::Mat(rig.d2, true);
  fs << "R" << mat(rig.r.data(), 3, 3) << "T" << mat(rig.t.data(), 3, 1);
  fs.release();
  expect_error([&] { read_rig(path("nosize.yaml")); }, ErrorKind::invalid_argument, {"nosize.yaml", "R1", "image_width"});
  // A wrong shape.
  fs.open(path("shape.yaml"), cv::FileStorage::WRITE);
  fs << "M1" << cv::Mat::eye(2, 2, CV_64F);
  fs.release();
  expect_error([&] { read_rig(path("shape.yaml")); }, ErrorKind::invalid_argument, {"shape.yaml", "M1", "4 values"});
  // Writing into a folder that does not exist.
  expect_error([&] { write_rig(path("no/such/rig.yaml"), rig); }, ErrorKind::io, {"no/such/rig.yaml"});
}

TEST_F(RigFile, AFileOverTheSizeLimitIsRefusedBeforeParsing) {
  // Issue 18: a 50 MB YAML list took 3.9 GB and 21 s to reject; the limit is checked before OpenCV parses.
  {
    std::ofstream big(path("big.yaml"));
    big << "%YAML:1.0\n---\nM1: [";
    for (std::uintmax_t written = 0; written <= kMaxConfigFileBytes; written += 3) big << "1, ";
    big << "1]\n";
  }
  const std::string size = std::to_string(fs::file_size(path("big.yaml"))) + " bytes";
  expect_error([&] { read_rig(path("big.yaml")); }, ErrorKind::io, {"big.yaml", size.c_str(), "1048576-byte (1 MiB) limit"});
}

TEST(ChessboardBoard, ParsesAndRefuses) {
  const ChessboardSpec b = parse_board("9x6", 0.025);
  EXPECT_EQ(b.columns, 9);
  EXPECT_EQ(b.rows, 6);
  EXPECT_EQ(b.square, 0.025);
  for (const char* bad : {"", "9", "9x", "x6", "9x6x2", "1x6", "9x-6", "9 x 6", "abc", "9x65"})
    EXPECT_THROW(parse_board(bad, 0.025), Error) << bad;
  EXPECT_THROW(parse_board("9x6", 0), Error);
  EXPECT_THROW(parse_board("9x6", -1), Error);
}

}  // namespace
