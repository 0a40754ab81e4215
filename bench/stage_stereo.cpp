// Stage "stereo": dense disparity of one rectified grey pair, host to host (upload, semi-global matching,
// download, speckle filter: aquavis::StereoDepth with the default matcher), beside OpenCV's StereoSGBM
// (MODE_SGBM_3WAY, the anchor; MODE_SGBM; MODE_HH4) and StereoBM on the same pair in the same run, with
// the parameters the data README measured them with (block 5, P1 = 8 * 25, P2 = 32 * 25, uniqueness 10,
// disp12MaxDiff 1, speckle 100 / 2; BM block 15). Sizes are fixed, as issue 17 asks: 450x375 with 64
// disparities and 640x480 with 128; the variant names the disparity count.
#include <fmt/format.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "aquavis/stereo_depth.hpp"
#include "stages.hpp"

namespace aquavis::bench {
namespace {

constexpr const char* kStage = "stereo";

struct Shape {
  int width, height, disparities;
  std::string variant() const { return fmt::format("{}d", disparities); }
};
const Shape kShapes[] = {{450, 375, 64}, {640, 480, 128}};

struct Pair {
  cv::Mat left, right;
};

// A textured slanted plane with a nearer box (disparities from a quarter to three quarters of the
// range), the right view rendered from the left by the disparity: the matcher's work does not depend on
// the content, but OpenCV's speckle and uniqueness passes see a realistic map.
Pair make_pair(const Shape& s) {
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> texel(0, 255);
  cv::Mat coarse(s.height / 4 + 1, s.width / 4 + 1, CV_8U);
  for (int y = 0; y < coarse.rows; ++y)
    for (int x = 0; x < coarse.cols; ++x) coarse.at<std::uint8_t>(y, x) = std::uint8_t(texel(rng));
  Pair p;
  cv::resize(coarse, p.left, cv::Size(s.width, s.height), 0, 0, cv::INTER_LINEAR);
  p.right = cv::Mat(s.height, s.width, CV_8U, cv::Scalar(0));
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      const bool box = x > s.width / 3 && x < 2 * s.width / 3 && y > s.height / 4 && y < 3 * s.height / 4;
      const int d = s.disparities / 4 + (box ? s.disparities / 2 : x * s.disparities / (8 * s.width));
      if (x - d >= 0) p.right.at<std::uint8_t>(y, x - d) = p.left.at<std::uint8_t>(y, x);
    }
  return p;
}

ConstImageView view_of(const cv::Mat& m) {
  return {m.ptr<std::uint8_t>(0), ImageDesc{m.cols, m.rows, 1, PixelFormat::u8}, std::size_t(m.step)};
}

struct Anchor {
  const char* impl;
  int mode;  // a StereoSGBM mode, or -1 for StereoBM
};
constexpr Anchor kAnchors[] = {{"opencv_sgbm_3way", cv::StereoSGBM::MODE_SGBM_3WAY},
                               {"opencv_sgbm", cv::StereoSGBM::MODE_SGBM},
                               {"opencv_sgbm_hh4", cv::StereoSGBM::MODE_HH4},
                               {"opencv_bm", -1}};

std::unique_ptr<FrameJob> opencv_job(const Anchor& a, const Shape& s) {
  auto pair = std::make_shared<Pair>(make_pair(s));
  cv::Ptr<cv::StereoMatcher> m;
  if (a.mode < 0) {
    auto bm = cv::StereoBM::create(s.disparities, 15);
    bm->setUniquenessRatio(10), bm->setSpeckleWindowSize(100), bm->setSpeckleRange(2), bm->setDisp12MaxDiff(1);
    m = bm;
  } else {
    m = cv::StereoSGBM::create(0, s.disparities, 5, 8 * 25, 32 * 25, 1, 0, 10, 100, 2, a.mode);
  }
  auto out = std::make_shared<cv::Mat>();
  return lambda_job([m, pair, out] { m->compute(pair->left, pair->right, *out); });
}

DeviceJobMaker device_job(const Shape& s) {
  return [s](Device& device) -> std::unique_ptr<FrameJob> {
    reference::SgmParams params;
    params.num_disparities = s.disparities;
    auto depth = std::make_shared<StereoDepth>(device, s.width, s.height, params);
    auto pair = std::make_shared<Pair>(make_pair(s));
    return lambda_job([depth, pair] { depth->disparity(view_of(pair->left), view_of(pair->right)); },
                      [depth] { return depth->last_timings(); });
  };
}

std::vector<BenchRow> run(const StageContext& ctx) {
  std::vector<BenchRow> rows;
  for (const Shape& s : kShapes) {
    if (ctx.options.include_anchor)
      for (const Anchor& a : kAnchors)
        add_row(ctx, rows, make_row(kStage, a.impl, opencv_cpu_device(), false, s.width, s.height, s.variant()),
                [a, s] { return opencv_job(a, s); });
    add_device_rows(ctx, rows, kStage, s.width, s.height, s.variant(), device_job(s));
  }
  return rows;
}

SetupJob setup(const BenchOptions&, int, int) { return {kShapes[0].variant(), device_job(kShapes[0])}; }

}  // namespace

StageEntry stereo_stage() { return {kStage, "opencv_sgbm_3way", &run, &setup}; }

}  // namespace aquavis::bench
