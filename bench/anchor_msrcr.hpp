// The anchor of the enhance stage: the same MSRCR written plainly with OpenCV on float images, the way
// one would without aquavis. True Gaussians (cv::GaussianBlur, reflect-101), cv::log, simplest colour
// balance with quantiles from std::nth_element. Its output is close to, not equal to, the reference's.
#pragma once
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "aquavis/msrcr_params.hpp"

namespace aquavis::bench {

inline constexpr const char* kAnchorMsrcrName = "opencv_gaussianblur_msrcr";

class AnchorMsrcr {
 public:
  // Effective sigmas and balance ranks for one size, as reference::plan_msrcr computes them.
  // Throws Error(invalid_argument) for bad parameters.
  AnchorMsrcr(const MsrcrParams& params, int width, int height);
  // bgr: CV_8UC3 of the planned size; out: CV_8UC3 (CV_8UC1 when params.gray). Buffers are reused.
  void run(const cv::Mat& bgr, cv::Mat& out);

 private:
  void retinex(const cv::Mat& intensity, cv::Mat& msr);
  void to_levels(const cv::Mat& v, cv::Mat& level);

  MsrcrParams params_;
  int width_, height_;
  std::vector<double> sigmas_;
  std::size_t rank_lo_ = 0, rank_hi_ = 0;
  // Workspace, kept between frames so that steady-state frames do not allocate.
  cv::Mat image_f_, gray_u8_, sum_, log_sum_, log_i_, blur_, log_blur_, diff_, scaled_, crf_;
  std::vector<cv::Mat> planes_, msr_, v_, levels_;
  std::vector<float> sorted_;
};

// One line for the report: "OpenCV <version> CPU, <threads> threads".
std::string anchor_device_name();

}  // namespace aquavis::bench
