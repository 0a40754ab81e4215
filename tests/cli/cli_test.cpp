// The aquavis command on good and bad inputs: one clear message, the documented exit code, no crash,
// and nothing half-written.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#if AQUAVIS_HAS_VIDEOIO
#include <opencv2/videoio.hpp>
#endif

#include "aquavis/otb.hpp"
#include "aquavis/synthetic_scene.hpp"
#include "command.hpp"
#include "support/backends.hpp"
#include "support/test_images.hpp"

namespace fs = std::filesystem;

namespace {

using Result = aquavis::test::CommandResult;
Result run(const std::string& args) { return aquavis::test::run_aquavis(args); }

class Cli : public aquavis::test::ScratchDir {
 protected:
  fs::path write_png(const std::string& name, int w, int h) {
    const auto img = aquavis::test::natural_image(w, h, 3, 5);
    const fs::path p = dir / name;
    cv::imwrite(p.string(), cv::Mat(h, w, CV_8UC3, const_cast<std::uint8_t*>(img.bytes.data())));
    return p;
  }
};

TEST_F(Cli, DevicesListsTheCpuBackend) {
  const auto r = run("devices");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("cpu:0"), std::string::npos) << r.output;
}

TEST_F(Cli, EnhancesAnImage) {
  const auto in = write_png("in.png", 40, 30);
  const auto r = run("enhance " + in.string() + " -o " + (dir / "out.png").string() + " --backend cpu");
  ASSERT_EQ(r.code, 0) << r.output;
  const cv::Mat out = cv::imread((dir / "out.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(out.cols, 40);
  EXPECT_EQ(out.rows, 30);
  EXPECT_EQ(out.channels(), 3);
}

TEST_F(Cli, GreyPathWritesOneChannel) {
  const auto in = write_png("in.png", 40, 30);
  const auto r = run("enhance " + in.string() + " -o " + (dir / "out.png").string() + " --backend cpu --gray --sigmas 3,9");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(cv::imread((dir / "out.png").string(), cv::IMREAD_UNCHANGED).channels(), 1);
}

TEST_F(Cli, AFolderKeepsItsFileNames) {
  fs::create_directories(dir / "in");
  write_png("in/a.png", 20, 10);
  write_png("in/b.png", 20, 10);
  const auto r = run("enhance " + (dir / "in").string() + " -o " + (dir / "out").string() + " --backend cpu -q");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "out/a.png"));
  EXPECT_TRUE(fs::exists(dir / "out/b.png"));
}

#if AQUAVIS_HAS_VIDEOIO
TEST_F(Cli, AVideoBecomesAVideoWithEveryFrame) {
  const fs::path in = dir / "in.avi";
  {
    cv::VideoWriter writer(in.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(32, 24));
    ASSERT_TRUE(writer.isOpened());
    for (int i = 0; i < 5; ++i) {
      const auto img = aquavis::test::natural_image(32, 24, 3, std::uint32_t(i));
      writer.write(cv::Mat(24, 32, CV_8UC3, const_cast<std::uint8_t*>(img.bytes.data())));
    }
  }
  const auto r = run("enhance " + in.string() + " -o " + (dir / "out.avi").string() + " --backend cpu -q");
  ASSERT_EQ(r.code, 0) << r.output;
  cv::VideoCapture out((dir / "out.avi").string());
  int frames = 0;
  for (cv::Mat m; out.read(m) && !m.empty();) {
    EXPECT_EQ(m.cols, 32);
    ++frames;
  }
  EXPECT_EQ(frames, 5);
}
#else
TEST_F(Cli, WithoutVideoioVideosCamerasAndStreamsAreClearInputErrors) {
  std::ofstream(dir / "in.avi") << "not opened";
  for (const std::string& input : {(dir / "in.avi").string(), std::string("rtsp://127.0.0.1:1/x")}) {
    const auto r = run("enhance " + input + " -o " + (dir / "out.avi").string() + " --backend cpu -q");
    EXPECT_EQ(r.code, 3) << r.output;
    EXPECT_NE(r.output.find("built without OpenCV videoio (AQUAVIS_WITH_VIDEOIO=OFF)"), std::string::npos) << r.output;
  }
  const auto in = write_png("in.png", 40, 30);
  EXPECT_EQ(run("enhance " + in.string() + " -o " + (dir / "out.png").string() + " --backend cpu -q").code, 0);
}
#endif

// A backend configured OFF (AQUAVIS_WITH_VULKAN=OFF, ...): listed as not built, and asking for it is exit 4.
TEST_F(Cli, ABackendThatIsNotBuiltIsListedAndAbsent) {
  const auto in = write_png("in.png", 40, 30);
  int checked = 0;
  for (const auto& [backend, name] : {std::pair{aquavis::Backend::vulkan, "Vulkan"}, std::pair{aquavis::Backend::opencl, "OpenCL"}}) {
    if (aquavis::test::backend_built(backend)) continue;
    ++checked;
    const std::string message = std::string("aquavis was built without ") + name;
    const auto devices = run("devices");
    EXPECT_EQ(devices.code, 0) << devices.output;
    EXPECT_NE(devices.output.find(message), std::string::npos) << devices.output;
    const auto r = run("enhance " + in.string() + " -o " + (dir / "out.png").string() + " --backend " +
                       std::string(aquavis::to_string(backend)));
    EXPECT_EQ(r.code, 4) << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << r.output;
  }
  if (checked == 0) GTEST_SKIP() << "every backend is built";
}

TEST_F(Cli, AMissingInputIsAnIoError) {
  const auto r = run("enhance " + (dir / "nope.png").string() + " -o " + (dir / "out.png").string());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("no such file"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out.png"));
}

TEST_F(Cli, ATruncatedImageIsAnIoError) {
  const auto in = write_png("full.png", 64, 64);
  std::ifstream f(in, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(f)), {});
  std::ofstream(dir / "cut.png", std::ios::binary) << bytes.substr(0, bytes.size() / 3);
  const auto r = run("enhance " + (dir / "cut.png").string() + " -o " + (dir / "out.png").string() + " --backend cpu");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("cut.png"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out.png"));
}

TEST_F(Cli, AnEmptyFileIsAnIoError) {
  std::ofstream(dir / "empty.png");
  const auto r = run("enhance " + (dir / "empty.png").string() + " -o " + (dir / "out.png").string());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("empty"), std::string::npos) << r.output;
}

TEST_F(Cli, AnEmptyFolderIsAnIoError) {
  fs::create_directories(dir / "none");
  const auto r = run("enhance " + (dir / "none").string() + " -o " + (dir / "out").string());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("no images"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST_F(Cli, MixedSizesStopWithTheFramesWrittenSoFarIntact) {
  fs::create_directories(dir / "in");
  write_png("in/a.png", 20, 10);
  write_png("in/b.png", 21, 10);
  const auto r = run("enhance " + (dir / "in").string() + " -o " + (dir / "out").string() + " --backend cpu -q");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("b.png"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("wrote 1 complete frame"), std::string::npos) << r.output;
  EXPECT_EQ(cv::imread((dir / "out/a.png").string()).cols, 20);
  EXPECT_FALSE(fs::exists(dir / "out/b.png"));
}

TEST_F(Cli, AnImageWhoseHeaderDeclaresTooManyPixelsIsAnIoErrorNamingTheLimit) {
  // Issue 18: a PNG header declaring 65535x65535 (over OpenCV's 2^30 pixels) gave OpenCV's assertion
  // text and exit 1. (fuzz/corpus/image_decode/huge-65535x65535.png, made by fuzz/make_corpus.py.)
  static const unsigned char huge[] = {
      0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0xff,
      0xff, 0x00, 0x00, 0xff, 0xff, 0x08, 0x02, 0x00, 0x00, 0x00, 0x39, 0x67, 0x4e, 0x07, 0x00, 0x00, 0x00, 0x0b, 0x49,
      0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0x60, 0x40, 0x05, 0x00, 0x00, 0x10, 0x00, 0x01, 0x39, 0xbd, 0x8f, 0x65, 0x00,
      0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};
  std::ofstream(dir / "huge.png", std::ios::binary).write(reinterpret_cast<const char*>(huge), sizeof huge);
  const auto r = run("enhance " + (dir / "huge.png").string() + " -o " + (dir / "out.png").string() + " --backend cpu -q");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("huge.png: the image is too large to decode: its header declares 65535x65535 (4294836225 pixels)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("OpenCV decodes at most 1073741824 pixels (OPENCV_IO_MAX_IMAGE_PIXELS)"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("Assertion failed"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out.png"));
}

TEST_F(Cli, AConfigurationFileOverTheSizeLimitIsAnIoError) {
  {
    std::ofstream big(dir / "big.yaml");
    big << "detect:\n  every: [";
    for (int i = 0; i < 600000; ++i) big << "1,";
    big << "1]\n";
  }
  const auto r = run("config --check " + (dir / "big.yaml").string());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("big.yaml: " + std::to_string(fs::file_size(dir / "big.yaml")) + " bytes, over the 1048576-byte (1 MiB) limit"),
            std::string::npos)
      << r.output;
}

TEST_F(Cli, AnUnwritableOutputIsAnIoError) {
  const auto in = write_png("in.png", 20, 10);
  const auto r = run("enhance " + in.string() + " -o " + (dir / "no/such/dir/out.png").string() + " --backend cpu");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("does not exist"), std::string::npos) << r.output;
}

TEST_F(Cli, BadOptionsAreUsageErrors) {
  const auto in = write_png("in.png", 20, 10);
  const std::string base = "enhance " + in.string() + " -o " + (dir / "o.png").string();
  auto r = run(base + " --sigmas 5,x");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--sigmas"), std::string::npos) << r.output;
  r = run(base + " --sigmas 5,-3");
  EXPECT_EQ(r.code, 2) << r.output;
  r = run(base + " --balance 60,50");
  EXPECT_EQ(r.code, 2) << r.output;
  r = run(base + " --backend cuda");
  EXPECT_EQ(r.code, 2) << r.output;
  r = run("frobnicate");
  EXPECT_EQ(r.code, 2) << r.output;
}

TEST_F(Cli, AMissingDeviceIsNotASilentFallback) {
  const auto in = write_png("in.png", 20, 10);
  const auto r = run("enhance " + in.string() + " -o " + (dir / "o.png").string() + " --backend vulkan --device 99");
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_NE(r.output.find("no device 99"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "o.png"));
}

// A CDnet-style sequence: a flat background and a bright square moving right from frame 10.
void write_sequence(const fs::path& root, int frames) {
  fs::create_directories(root / "input");
  for (int t = 1; t <= frames; ++t) {
    cv::Mat m(60, 80, CV_8UC3, cv::Scalar(70, 90, 110));
    if (t >= 10) m(cv::Rect(5 + 2 * t, 20, 12, 12)).setTo(cv::Scalar(240, 240, 240));
    char name[32];
    std::snprintf(name, sizeof name, "in%06d.jpg", t);
    cv::imwrite((root / "input" / name).string(), m);
  }
}

TEST_F(Cli, DetectWritesMasksNamedAfterTheFramesAndBoxesAsJsonLines) {
  write_sequence(dir / "seq", 25);
  std::ofstream(dir / "seq/input/in000015.jpg", std::ios::trunc) << "not a jpeg";  // a corrupt frame
  const auto r = run("detect " + (dir / "seq").string() + " --backend cpu -q --masks " + (dir / "masks").string() +
                     " --boxes " + (dir / "boxes.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("skipping frame 15"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / "masks/in000001.png"));
  EXPECT_FALSE(fs::exists(dir / "masks/in000015.png"));
  const cv::Mat mask = cv::imread((dir / "masks/in000020.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mask.type(), CV_8UC1);
  EXPECT_EQ(mask.at<std::uint8_t>(26, 5 + 40 + 6), 255);  // inside the square at frame 20
  EXPECT_EQ(mask.at<std::uint8_t>(5, 5), 0);
  std::ifstream boxes(dir / "boxes.jsonl");
  std::string line, last;
  int lines = 0;
  while (std::getline(boxes, line)) {
    ++lines;
    last = line;
  }
  EXPECT_EQ(lines, 24);
  EXPECT_NE(last.find("\"frame\":25"), std::string::npos) << last;
  EXPECT_NE(last.find("\"target\":{"), std::string::npos) << last;
}

TEST_F(Cli, DetectInIdleModeWritesFullSizeMasksAndHonoursTheRegionOfInterest) {
  write_sequence(dir / "seq", 25);
  cv::Mat roi(60, 80, CV_8UC1, cv::Scalar(0));
  roi(cv::Rect(0, 0, 40, 60)).setTo(255);  // the left half: the square leaves it after frame 12
  cv::imwrite((dir / "roi.png").string(), roi);
  const auto r = run("detect " + (dir / "seq").string() + " --backend cpu -q --downscale 2 --min-area 4 --roi " +
                     (dir / "roi.png").string() + " --masks " + (dir / "masks").string() + " --boxes " +
                     (dir / "boxes.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const cv::Mat early = cv::imread((dir / "masks/in000011.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(early.cols, 80);  // full size although detected at 40 x 30
  EXPECT_EQ(early.at<std::uint8_t>(26, 5 + 22 + 6), 255);
  const cv::Mat late = cv::imread((dir / "masks/in000025.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::countNonZero(late), 0) << "the square is outside the region of interest";
  std::ifstream boxes(dir / "boxes.jsonl");
  std::string line;
  while (std::getline(boxes, line)) EXPECT_NE(line.find("\"global_change\":false"), std::string::npos) << line;
}

// Shadows: a square of the flat background darkened to 0.7, moving right from frame 10 (lossless PNGs).
TEST_F(Cli, DetectWithShadowsWritesTheShadowLabelAndFindsNoRegionInAShadow) {
  fs::create_directories(dir / "seq/input");
  for (int t = 1; t <= 25; ++t) {
    cv::Mat m(60, 80, CV_8UC3, cv::Scalar(70, 90, 110));
    if (t >= 10) m(cv::Rect(5 + 2 * t, 20, 12, 12)).setTo(cv::Scalar(49, 63, 77));
    char name[32];
    std::snprintf(name, sizeof name, "in%06d.png", t);
    cv::imwrite((dir / "seq/input" / name).string(), m);
  }
  const std::string base = "detect " + (dir / "seq").string() + " --backend cpu -q";
  auto r = run(base + " --shadows --shadow-label 127 --shadow-tau 0.6 --masks " + (dir / "masks").string() + " --boxes " +
               (dir / "boxes.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const cv::Mat mask = cv::imread((dir / "masks/in000020.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mask.type(), CV_8UC1);
  EXPECT_EQ(mask.at<std::uint8_t>(26, 5 + 40 + 6), 127);  // inside the shadow at frame 20
  EXPECT_EQ(mask.at<std::uint8_t>(5, 5), 0);
  std::ifstream boxes(dir / "boxes.jsonl");
  std::string line;
  while (std::getline(boxes, line))
    EXPECT_NE(line.find("\"regions\":[]"), std::string::npos) << "a shadow is no region: " << line;
  r = run(base + " --masks " + (dir / "plain").string());  // shadows off: the square is foreground
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(cv::imread((dir / "plain/in000020.png").string(), cv::IMREAD_UNCHANGED).at<std::uint8_t>(26, 5 + 40 + 6), 255);
  r = run(base + " --shadows --shadow-label 5");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("shadow_label"), std::string::npos) << r.output;
  r = run(base + " --shadows --shadow-tau 1");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("shadow_tau"), std::string::npos) << r.output;
}

TEST_F(Cli, DetectMaskMinAreaClearsTheDroppedRegionsFromTheMasks) {
  write_sequence(dir / "seq", 20);
  // The square (144 pixels) is below --min-area 200: no region either way, in the mask only with the filter off.
  const std::string base = "detect " + (dir / "seq").string() + " --backend cpu -q --min-area 200";
  auto r = run(base + " --mask-min-area false --masks " + (dir / "kept").string());
  ASSERT_EQ(r.code, 0) << r.output;
  r = run(base + " --masks " + (dir / "cleared").string());  // on by default (issue 16)
  ASSERT_EQ(r.code, 0) << r.output;
  const cv::Mat kept = cv::imread((dir / "kept/in000020.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat cleared = cv::imread((dir / "cleared/in000020.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(kept.empty());
  ASSERT_FALSE(cleared.empty());
  EXPECT_EQ(kept.at<std::uint8_t>(26, 5 + 40 + 6), 255);
  EXPECT_EQ(cv::countNonZero(cleared), 0);
}

TEST_F(Cli, BadDetectOptionsAreUsageErrorsNamingTheOption) {
  write_sequence(dir / "seq", 3);
  const std::string base = "detect " + (dir / "seq").string() + " --backend cpu -q";
  auto r = run(base + " --morphology eox");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("eox"), std::string::npos) << r.output;
  r = run(base + " --downscale 9");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("downscale"), std::string::npos) << r.output;
  r = run(base + " --target biggest");
  EXPECT_EQ(r.code, 2) << r.output;
  r = run(base + " --global-change 0");
  EXPECT_EQ(r.code, 2) << r.output;
  r = run(base + " --roi " + (dir / "missing.png").string());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("missing.png"), std::string::npos) << r.output;
}

// An OTB-style sequence: a textured square moving right over a flat background; tab-separated 1-based
// ground truth without a final newline.
void write_tracking_sequence(const fs::path& root, int frames) {
  fs::create_directories(root / "img");
  std::ofstream gt(root / "groundtruth_rect.txt");
  for (int t = 1; t <= frames; ++t) {
    cv::Mat m(90, 120, CV_8UC3, cv::Scalar(70, 90, 110));
    const cv::Rect box(10 + 2 * t, 30, 16, 16);
    for (int y = 0; y < box.height; ++y)
      for (int x = 0; x < box.width; ++x)
        m.at<cv::Vec3b>(box.y + y, box.x + x) = (x / 4 + y / 4) % 2 ? cv::Vec3b(240, 240, 240) : cv::Vec3b(10, 10, 10);
    char name[32];
    std::snprintf(name, sizeof name, "%04d.png", t);
    cv::imwrite((root / "img" / name).string(), m);
    gt << box.x + 1 << "\t" << box.y + 1 << "\t" << box.width << "\t" << box.height << (t < frames ? "\n" : "");
  }
}

TEST_F(Cli, TrackWritesABoxPerFrameStartingWithTheInitialBox) {
  write_tracking_sequence(dir / "seq", 20);
  const auto r = run("track " + (dir / "seq").string() + " --init 12.5,30,16,16 --tracker fct --backend cpu -q --boxes " +
                     (dir / "boxes.txt").string() + " --json " + (dir / "track.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream boxes(dir / "boxes.txt");
  std::vector<std::string> rows;
  for (std::string line; std::getline(boxes, line);) rows.push_back(line);
  ASSERT_EQ(rows.size(), 20u);
  EXPECT_EQ(rows[0], "12.5,30,16,16");
  double x = 0, y = 0, w = 0, h = 0;
  ASSERT_EQ(std::sscanf(rows[19].c_str(), "%lf,%lf,%lf,%lf", &x, &y, &w, &h), 4) << rows[19];
  EXPECT_NEAR(x, 50, 1.0) << rows[19];  // the square is at 10 + 2 * 20 in the last frame
  EXPECT_NEAR(y, 30, 1.0) << rows[19];
  EXPECT_EQ(w, 16);
  std::ifstream json(dir / "track.jsonl");
  std::string last;
  for (std::string line; std::getline(json, line);) last = line;
  EXPECT_NE(last.find("\"state\":\"tracking\""), std::string::npos) << last;
  EXPECT_NE(last.find("\"score\""), std::string::npos) << last;
}

// Keeps the first third of a file: a truncated image, as a copy cut short leaves it.
void cut_to_a_third(const fs::path& p) {
  std::string bytes;
  {
    std::ifstream in(p, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 3);
}

TEST_F(Cli, TrackKeepsARowForACorruptFrameRepeatingTheLastBox) {
  write_tracking_sequence(dir / "seq", 20);
  cut_to_a_third(dir / "seq/img/0008.png");
  const auto r = run("track " + (dir / "seq").string() + " --init 12,30,16,16 --backend cpu -q --boxes " + (dir / "boxes.txt").string() +
                     " --json " + (dir / "track.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("skipping frame 8"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0008.png"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 corrupt frame(s) skipped (frame 8)"), std::string::npos) << r.output;
  std::ifstream boxes(dir / "boxes.txt");
  std::vector<std::string> rows;
  for (std::string line; std::getline(boxes, line);) rows.push_back(line);
  ASSERT_EQ(rows.size(), 20u) << "one row per frame, the corrupt one included";
  EXPECT_EQ(rows[7], rows[6]) << "the corrupt frame's row repeats the last box";
  double x = 0, y = 0, w = 0, h = 0;
  ASSERT_EQ(std::sscanf(rows[19].c_str(), "%lf,%lf,%lf,%lf", &x, &y, &w, &h), 4) << rows[19];
  EXPECT_NEAR(x, 50, 1.5) << "the last row is the last frame's box: " << rows[19];
  std::ifstream json(dir / "track.jsonl");
  std::vector<std::string> lines;
  for (std::string line; std::getline(json, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 20u);
  EXPECT_NE(lines[7].find("\"frame\":8"), std::string::npos) << lines[7];
  EXPECT_NE(lines[7].find("\"corrupt\":true"), std::string::npos) << lines[7];
  EXPECT_EQ(lines[8].find("corrupt"), std::string::npos) << lines[8];
  EXPECT_NE(lines[19].find("\"frame\":20"), std::string::npos) << lines[19];
}

TEST_F(Cli, TrackNeedsItsFirstFrame) {
  write_tracking_sequence(dir / "seq", 5);
  cut_to_a_third(dir / "seq/img/0001.png");
  const auto r = run("track " + (dir / "seq").string() + " --init 12,30,16,16 --backend cpu -q --boxes " + (dir / "boxes.txt").string());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("the first frame cannot be decoded"), std::string::npos) << r.output;
}

TEST_F(Cli, EnhanceSkipsACorruptFileOfAFolder) {
  fs::create_directories(dir / "in");
  write_png("in/a.png", 20, 10);
  cut_to_a_third(write_png("in/b.png", 20, 10));
  write_png("in/c.png", 20, 10);
  const auto r = run("enhance " + (dir / "in").string() + " -o " + (dir / "out").string() + " --backend cpu -q");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("skipping frame 2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("enhanced 2 frame(s)"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / "out/a.png"));
  EXPECT_FALSE(fs::exists(dir / "out/b.png"));
  EXPECT_TRUE(fs::exists(dir / "out/c.png"));
}

TEST_F(Cli, AnOutputThatCannotBeWrittenIsAnIoErrorNotAShortFile) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full here";
  write_tracking_sequence(dir / "seq", 4);
  const std::string seq = (dir / "seq").string();
  auto r = run("detect " + seq + " --backend cpu -q --boxes /dev/full");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("/dev/full: cannot write"), std::string::npos) << r.output;
  r = run("track " + seq + " --init 12,30,16,16 --backend cpu -q --json /dev/full");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("/dev/full: cannot write"), std::string::npos) << r.output;
  r = run("run " + seq + " --backend cpu -q --json /dev/full");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("/dev/full: cannot write"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ended: stopped by the error below"), std::string::npos) << "the summary is printed: " << r.output;
}

TEST_F(Cli, BadTrackInputsAreClearErrors) {
  write_tracking_sequence(dir / "seq", 3);
  const std::string base = "track " + (dir / "seq").string() + " --backend cpu -q";
  auto r = run(base + " --init 1,2,3");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--init"), std::string::npos) << r.output;
  r = run(base + " --init 1,2,x,4");
  EXPECT_EQ(r.code, 2) << r.output;
  r = run(base + " --init 500,20,10,10");  // outside the 120x90 frame
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("does not overlap"), std::string::npos) << r.output;
  r = run(base + " --init 10,20,0,10");
  EXPECT_EQ(r.code, 2) << r.output;
  r = run(base + " --init 10,20,10,10 --kalman fast");
  EXPECT_EQ(r.code, 2) << r.output;
  r = run("track " + (dir / "missing").string() + " --init 1,2,3,4 -q");
  EXPECT_EQ(r.code, 3) << r.output;
}

// A CDnet-layout sequence numbered from `first` (SBI numbers from 0), a bright square sliding over a
// textured background; frames [first + warmup, first + frames) scored, no ROI.bmp (the whole frame).
void write_detection_sequence(const fs::path& root, int first, int frames, int warmup) {
  fs::create_directories(root / "input");
  fs::create_directories(root / "groundtruth");
  const auto bg = aquavis::test::natural_image(96, 72, 3, 7);
  for (int i = 0; i < frames; ++i) {
    cv::Mat img = cv::Mat(72, 96, CV_8UC3, const_cast<std::uint8_t*>(bg.bytes.data())).clone(), gt(72, 96, CV_8UC1, cv::Scalar(0));
    const cv::Rect box(8 + 3 * i, 20, 16, 16);
    img(box).setTo(cv::Scalar(250, 250, 250));
    gt(box).setTo(255);
    char name[32];
    std::snprintf(name, sizeof name, "%06d", first + i);
    cv::imwrite((root / "input" / (std::string("in") + name + ".png")).string(), img);
    cv::imwrite((root / "groundtruth" / (std::string("gt") + name + ".png")).string(), gt);
  }
  std::ofstream(root / "temporalROI.txt") << first + warmup << " " << first + frames - 1 << "\n";
}

TEST_F(Cli, EvalDetectScoresManySequencesWithTheAnchorsAndWritesEveryReport) {
  write_detection_sequence(dir / "ucsd_boats", 0, 24, 4);    // a name of the tuning split
  write_detection_sequence(dir / "mine_square", 1, 20, 0);  // outside the split: category "mine"
  const std::string json = (dir / "d.json").string(), md = (dir / "d.md").string(), png = (dir / "d.png").string();
  auto r = run("eval detect " + (dir / "ucsd_boats").string() + " " + (dir / "mine_square").string() +
               " --anchors --backend cpu -q --json " + json + " --markdown " + md + " --plot " + png);
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* want : {"mean over category water (1 sequences)", "mean over tuning split", "mean over outside the split", "GSOC", "KNN"})
    EXPECT_NE(r.output.find(want), std::string::npos) << want << "\n" << r.output;
  std::ifstream in(json);
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["sequences"].size(), 2u);
  EXPECT_EQ(j["sequences"][0]["split"], "tuning");
  EXPECT_EQ(j["sequences"][0]["scored"], 20);  // frames 4..23 of 0..23
  EXPECT_EQ(j["sequences"][1]["category"], "mine");
  EXPECT_TRUE(j["sequences"][1]["split"].is_null());
  EXPECT_GT(j["sequences"][0]["methods"]["aquavis gmm"]["f"].get<double>(), 0.8) << j.dump(1);
  EXPECT_EQ(j["methods"].size(), 6u);
  EXPECT_TRUE(fs::exists(md) && fs::file_size(md) > 200);
  EXPECT_FALSE(cv::imread(png).empty());
  // --split keeps the tuning sequence only; a missing scored ground truth is an input error (3).
  r = run("eval detect " + (dir / "ucsd_boats").string() + " " + (dir / "mine_square").string() + " --split tuning --backend cpu -q");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("mine_square ("), std::string::npos) << r.output;
  fs::remove(dir / "ucsd_boats/groundtruth/gt000010.png");
  r = run("eval detect " + (dir / "ucsd_boats").string() + " --backend cpu -q");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("frame 10 is scored"), std::string::npos) << r.output;
  EXPECT_EQ(run("eval detect " + (dir / "ucsd_boats").string() + " --split some").code, 2);
}

TEST_F(Cli, EvalTrackScoresOtbSequencesAndWritesPlots) {
  write_tracking_sequence(dir / "seq", 20);
  const auto r = run("eval track " + (dir / "seq").string() + " --tracker fct --backend cpu --kalman imm --plots " + (dir / "plots").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("aquavis fct+kalman(imm)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("aquavis fct (no prediction)"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / "plots/overall.png"));
  EXPECT_TRUE(fs::exists(dir / "plots/seq.png"));
  const auto missing = run("eval track " + (dir / "nothing").string() + " --backend cpu");
  EXPECT_EQ(missing.code, 3) << missing.output;
}

TEST_F(Cli, SceneWritesAnOtbSequenceThatEvalTrackScores) {
  auto r = run("scene " + (dir / "fish").string() + " --frames 12 --width 160 --height 120 --speed 2");
  ASSERT_EQ(r.code, 0) << r.output;
  int frames = 0;
  for (const auto& e : fs::directory_iterator(dir / "fish/img")) frames += e.path().extension() == ".png";
  EXPECT_EQ(frames, 12);
  const auto truth = aquavis::otb::read_groundtruth(dir / "fish/groundtruth_rect.txt");
  ASSERT_EQ(truth.size(), 12u);
  const aquavis::SyntheticScene scene(aquavis::SyntheticSceneParams{160, 120, 12, 15.0, 2.0, 1});
  for (int i : {0, 11}) {  // 1-based in the file, 0-based once read, to the written precision
    ASSERT_TRUE(truth[std::size_t(i)]);
    EXPECT_NEAR(truth[std::size_t(i)]->x, scene.target_box(i).x, 0.006);
    EXPECT_NEAR(truth[std::size_t(i)]->w, scene.target_box(i).w, 0.006);
  }
  EXPECT_FALSE(fs::exists(dir / "fish/groundtruth_rect.txt.partial"));
  r = run("eval track " + (dir / "fish").string() + " --backend cpu");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("fish "), std::string::npos) << r.output;
  EXPECT_EQ(run("scene " + (dir / "bad").string() + " --speed 0").code, 2);
}

TEST_F(Cli, SceneWritesTheSeedsWanderPathAndRejectsAnUnknownPath) {
  auto r = run("scene " + (dir / "wander").string() + " --frames 30 --width 160 --height 120 --seed 4 --path wander");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("path wander"), std::string::npos) << r.output;
  const auto truth = aquavis::otb::read_groundtruth(dir / "wander/groundtruth_rect.txt");
  ASSERT_EQ(truth.size(), 30u);
  aquavis::SyntheticSceneParams p{160, 120, 30, 15.0, 1.0, 4};
  p.path = aquavis::FishPath::wander;
  const aquavis::SyntheticScene scene(p), eight(aquavis::SyntheticSceneParams{160, 120, 30, 15.0, 1.0, 4});
  for (int i : {0, 17, 29}) {
    ASSERT_TRUE(truth[std::size_t(i)]);
    EXPECT_NEAR(truth[std::size_t(i)]->x, scene.target_box(i).x, 0.006);
    EXPECT_NEAR(truth[std::size_t(i)]->y, scene.target_box(i).y, 0.006);
    EXPECT_GT(std::abs(truth[std::size_t(i)]->x - eight.target_box(i).x), 0.01) << "frame " << i << " drew the figure-of-eight";
  }
  r = run("scene " + (dir / "bad").string() + " --frames 3 --path spiral");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--path"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "bad/groundtruth_rect.txt"));
}

TEST_F(Cli, RunWithoutInputDetectsAndTracksTheFishOfTheSyntheticScene) {
  const auto r = run("run --frames 20 -q --backend cpu -o " + (dir / "run").string() + " --json " + (dir / "run.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("synthetic"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("accuracy on the synthetic scene"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("track ms p50"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / "run/frame_000003.png"));
  std::ifstream json(dir / "run.jsonl");
  int lines = 0, tracking = 0;
  for (std::string line; std::getline(json, line); ++lines) tracking += line.find("\"mode\":\"track\"") != std::string::npos;
  EXPECT_EQ(lines, 20);
  EXPECT_GT(tracking, 0) << "the pipeline should wake on the fish within 20 frames";
  std::ifstream again(dir / "run.jsonl");
  std::string last;
  for (std::string line; std::getline(again, line);) last = line;
  EXPECT_NE(last.find("\"command\""), std::string::npos) << last;
}

}  // namespace

namespace {
// The AUC column of the row whose first two fields are `sequence` and `tracker` in eval track's table.
double auc_of(const std::string& output, const std::string& sequence, const std::string& tracker) {
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind(sequence + " ", 0) != 0) continue;
    const std::size_t at = line.find(tracker);
    if (at == std::string::npos) continue;
    std::istringstream numbers(line.substr(at + tracker.size()));
    double success = 0, auc = -1;
    numbers >> success >> auc;
    return auc;
  }
  return -1;
}
}  // namespace

TEST_F(Cli, EvalTrackSeedsScoresTheMeanOfOneRunPerSeedAndTheAblationSeedBySeed) {
  ASSERT_EQ(run("scene " + (dir / "fish").string() + " --frames 20 --width 160 --height 120 --speed 2").code, 0);
  const std::string seq = (dir / "fish").string();
  const std::string with = "aquavis fct+kalman(imm)", without = "aquavis fct (no prediction)";
  double single_with = 0, single_without = 0;
  for (int seed : {5, 6}) {
    const auto r = run("eval track " + seq + " --tracker fct --backend cpu --kalman imm --seed " + std::to_string(seed));
    ASSERT_EQ(r.code, 0) << r.output;
    ASSERT_GE(auc_of(r.output, "fish", with), 0.0) << r.output;  // -1: no such row
    ASSERT_GE(auc_of(r.output, "fish", without), 0.0) << r.output;
    single_with += auc_of(r.output, "fish", with) / 2;
    single_without += auc_of(r.output, "fish", without) / 2;
  }
  const auto r = run("eval track " + seq + " --tracker fct --backend cpu --kalman imm --seed 5 --seeds 2");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("the mean of 2 runs, seeds 5..6"), std::string::npos) << r.output;
  EXPECT_NEAR(auc_of(r.output, "fish", with), single_with, 0.0011) << r.output;  // printed to 3 decimals
  EXPECT_NEAR(auc_of(r.output, "fish", without), single_without, 0.0011) << r.output;
  const double difference = single_with - single_without;
  EXPECT_NE(r.output.find("ablation over seeds 5..6: " + with + " minus no prediction, mean AUC"), std::string::npos) << r.output;
  const std::size_t at = r.output.find("minus no prediction, mean AUC ");
  ASSERT_NE(at, std::string::npos) << r.output;
  EXPECT_NEAR(std::stod(r.output.substr(at + 30)), difference, 0.0021) << r.output;
  // Siam draws nothing at random: several seeds would be the same run repeated.
  const auto siam = run("eval track " + seq + " --backend cpu --tracker siam --seeds 2");
  EXPECT_NE(siam.code, 0);
  EXPECT_NE(siam.output.find("--seeds"), std::string::npos) << siam.output;
}

// The nano tracker has no motion model: one run whatever --kalman says, no "(no prediction)" row, and a
// line that says so.
TEST_F(Cli, EvalTrackRunsNanoOnceWithoutAnAblation) {
  ASSERT_EQ(run("scene " + (dir / "fish").string() + " --frames 12 --width 160 --height 120 --speed 2").code, 0);
  const auto r = run("eval track " + (dir / "fish").string() + " --backend cpu --tracker nano --kalman imm");
  if (r.code == 2 && r.output.find("AQUAVIS_WITH_DNN=OFF") != std::string::npos) GTEST_SKIP() << "built without OpenCV dnn";
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("aquavis nano has no motion model: one run, no \"(no prediction)\" ablation row"), std::string::npos)
      << r.output;
  EXPECT_GE(auc_of(r.output, "fish", "aquavis nano"), 0.0) << r.output;
  const std::size_t said = r.output.find("(no prediction)");  // in the line above only: no such row
  EXPECT_EQ(r.output.find("(no prediction)", said + 1), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("kalman("), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("ablation over"), std::string::npos) << r.output;
}

TEST_F(Cli, EvalTrackVotProtocolScoresAccuracyFailuresAndEaoForEveryTracker) {
  ASSERT_EQ(run("scene " + (dir / "fish").string() + " --frames 30 --width 160 --height 120 --speed 2").code, 0);
  auto r = run("eval track " + (dir / "fish").string() + " --tracker fct --backend cpu --protocol vot --anchors --json " +
               (dir / "v.json").string() + " --markdown " + (dir / "v.md").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("VOT reset-based protocol: re-initialised 5 frames after a failure, 10-frame burn-in"), std::string::npos)
      << r.output;
  std::ifstream in(dir / "v.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["protocol"], "vot");
  const auto& runs = j["sequences"][0]["runs"];
  ASSERT_EQ(runs.size(), 4u) << "fct (no prediction by default: no ablation row), MIL, KCF, CSRT";
  for (const auto& run : runs) {
    EXPECT_EQ(run["vot"]["frames"], 30) << run;
    EXPECT_GE(run["vot"]["failures"].get<int>(), 0) << run;
    // An IoU, or null when every tracked frame fell in a burn-in (FCT and MIL fail often on this small fish).
    if (!run["vot"]["accuracy"].is_null()) {
      EXPECT_LE(run["vot"]["accuracy"].get<double>(), 1.0) << run;
    }
  }
  EXPECT_GT(runs[3]["vot"]["accuracy"].get<double>(), 0.5) << "CSRT holds the fish: " << runs[3];
  EXPECT_TRUE(fs::exists(dir / "v.md"));
  EXPECT_EQ(run("eval track " + (dir / "fish").string() + " --tracker fct --backend cpu --protocol vot --seeds 3").code, 2);
  EXPECT_EQ(run("eval track " + (dir / "fish").string() + " --backend cpu --protocol eao").code, 2);
}

// The split is matched by folder name: synthetic scenes written as "Crossing" (tuning) and "Girl"
// (validation), beside one outside the split, need no data set.
TEST_F(Cli, EvalTrackSplitKeepsOneSetAndSummarisesEachSetWithItsSpread) {
  for (const char* name : {"Crossing", "Girl", "fish"})
    ASSERT_EQ(run("scene " + (dir / name).string() + " --frames 12 --width 160 --height 120 --speed 2").code, 0);
  const std::string seqs = (dir / "Crossing").string() + " " + (dir / "Girl").string() + " " + (dir / "fish").string();
  auto r = run("eval track " + seqs + " --tracker fct --backend cpu --split tuning");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("Crossing      tuning"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("Girl          "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("tuning: 1 sequences (Crossing)"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("validation: "), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("all: "), std::string::npos) << "one set: no 'all' summary\n" << r.output;

  r = run("eval track " + seqs + " --tracker fct --backend cpu --models cv,off --json " + (dir / "e.json").string() + " --markdown " +
          (dir / "e.md").string());
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* line : {"tuning: 1 sequences (Crossing)", "validation: 1 sequences (Girl)", "other: 1 sequences (fish)",
                           "all: 3 sequences (Crossing, Girl, fish)", "AUC min", "aquavis fct+kalman(cv) minus no prediction"})
    EXPECT_NE(r.output.find(line), std::string::npos) << line << "\n" << r.output;
  std::ifstream in(dir / "e.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["sequences"].size(), 3u);
  EXPECT_EQ(j["sequences"][1]["set"], "validation");
  ASSERT_EQ(j["sets"].size(), 4u);
  const auto& all = j["sets"][3];
  EXPECT_EQ(all["set"], "all");
  ASSERT_EQ(all["trackers"].size(), 2u);
  EXPECT_EQ(all["trackers"][0]["tracker"], "aquavis fct+kalman(cv)");
  EXPECT_EQ(all["trackers"][1]["tracker"], "aquavis fct");
  // The spread is over the per-sequence AUCs of the set, and the mean is their mean.
  std::vector<double> aucs;
  for (const auto& s : j["sequences"]) aucs.push_back(s["runs"][0]["auc"].get<double>());
  const double mean = (aucs[0] + aucs[1] + aucs[2]) / 3;
  EXPECT_NEAR(all["trackers"][0]["auc"].get<double>(), mean, 1e-9);
  EXPECT_DOUBLE_EQ(all["trackers"][0]["auc_spread"]["min"].get<double>(), *std::min_element(aucs.begin(), aucs.end()));
  EXPECT_DOUBLE_EQ(all["trackers"][0]["auc_spread"]["max"].get<double>(), *std::max_element(aucs.begin(), aucs.end()));
  double ss = 0;
  for (double a : aucs) ss += (a - mean) * (a - mean);
  EXPECT_NEAR(all["trackers"][0]["auc_spread"]["stddev"].get<double>(), std::sqrt(ss / 3), 1e-9);
  EXPECT_EQ(j["sets"][0]["trackers"][0]["auc_spread"]["stddev"].get<double>(), 0.0) << "one sequence";
  std::ifstream md(dir / "e.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("### validation (1 sequences: Girl)"), std::string::npos) << text;
  EXPECT_NE(text.find("| Girl | validation |"), std::string::npos) << text;

  r = run("eval track " + (dir / "Crossing").string() + " --backend cpu --split validation");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("Girl, Deer"), std::string::npos) << "names what the set holds\n" << r.output;
  EXPECT_EQ(run("eval track " + seqs + " --backend cpu --split test").code, 2);
  EXPECT_EQ(run("eval track " + seqs + " --backend cpu --models cv,fast").code, 2);
  r = run("eval track " + (dir / "fish").string() + " --tracker fct --backend cpu --models cv --set track.kalman.gate=6");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("aquavis fct+kalman(cv, gate 6)"), std::string::npos) << r.output;
}
