// The OpenCV anchor of the enhance stage (see anchor_msrcr.hpp).
#include "anchor_msrcr.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "aquavis/error.hpp"

namespace aquavis::bench {

AnchorMsrcr::AnchorMsrcr(const MsrcrParams& params, int width, int height)
    : params_(params), width_(width), height_(height) {
  validate(params);
  if (width < 1 || height < 1)
    throw Error(ErrorKind::invalid_argument,
                "anchor MSRCR: size must be positive, got " + std::to_string(width) + "x" + std::to_string(height));
  for (float s : params.sigmas)
    sigmas_.push_back(params.sigma_reference_width > 0 ? double(s) * width / params.sigma_reference_width : double(s));
  // The reference's ranks: lo = floor(n low%), hi = ceil(n (1 - high%)) - 1, clamped to [lo, n - 1].
  const double n = double(width) * double(height);
  const double lo = std::floor(n * params.low_clip_percent / 100.0);
  const double hi = std::clamp(std::ceil(n * (1.0 - params.high_clip_percent / 100.0)) - 1.0, lo, n - 1.0);
  rank_hi_ = std::size_t(hi);
  rank_lo_ = std::min(std::size_t(lo), rank_hi_);
}

// MSR = mean over scales of ln I - ln G_sigma * I.
void AnchorMsrcr::retinex(const cv::Mat& intensity, cv::Mat& msr) {
  cv::log(intensity, log_i_);
  msr.create(intensity.size(), CV_32FC1);
  msr.setTo(0.0);
  for (double sigma : sigmas_) {
    cv::GaussianBlur(intensity, blur_, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT_101);
    cv::log(blur_, log_blur_);
    cv::subtract(log_i_, log_blur_, diff_);
    cv::add(msr, diff_, msr);
  }
  msr.convertTo(msr, CV_32F, 1.0 / double(sigmas_.size()));
}

// Simplest colour balance (clip low%/high%, stretch to 0..255) or gain * v + offset.
void AnchorMsrcr::to_levels(const cv::Mat& v, cv::Mat& level) {
  if (params_.output == MsrcrOutput::gain_offset) {
    v.convertTo(level, CV_8U, params_.gain, params_.offset);
    return;
  }
  const float* data = v.ptr<float>();  // continuous: created by OpenCV at full size
  sorted_.assign(data, data + v.total());
  std::nth_element(sorted_.begin(), sorted_.begin() + std::ptrdiff_t(rank_lo_), sorted_.end());
  const double lo = sorted_[rank_lo_];
  std::nth_element(sorted_.begin() + std::ptrdiff_t(rank_lo_), sorted_.begin() + std::ptrdiff_t(rank_hi_), sorted_.end());
  const double hi = sorted_[rank_hi_];
  const double scale = hi > lo ? 255.0 / (hi - lo) : 0.0;
  v.convertTo(level, CV_8U, scale, -lo * scale);  // rounds and saturates to 0..255
}

void AnchorMsrcr::run(const cv::Mat& bgr, cv::Mat& out) {
  if (bgr.type() != CV_8UC3 || bgr.cols != width_ || bgr.rows != height_)
    throw Error(ErrorKind::invalid_argument, "anchor MSRCR: expected an 8-bit B,G,R image of " + std::to_string(width_) +
                                                 "x" + std::to_string(height_));
  if (params_.gray) {
    cv::cvtColor(bgr, gray_u8_, cv::COLOR_BGR2GRAY);
    gray_u8_.convertTo(image_f_, CV_32F, 1.0, 1.0);  // I = pixel + 1
    msr_.resize(1);
    retinex(image_f_, msr_[0]);
    to_levels(msr_[0], out);
    return;
  }
  bgr.convertTo(image_f_, CV_32FC3, 1.0, 1.0);  // I = pixel + 1
  cv::split(image_f_, planes_);
  msr_.resize(3);
  v_.resize(3);
  levels_.resize(3);
  cv::add(planes_[0], planes_[1], sum_);
  cv::add(sum_, planes_[2], sum_);
  cv::log(sum_, log_sum_);
  for (int c = 0; c < 3; ++c) {
    const auto k = std::size_t(c);
    retinex(planes_[k], msr_[k]);
    // CRF = ln(alpha I_c) - ln(sum_k I_k);  v = CRF * MSR.
    planes_[k].convertTo(scaled_, CV_32F, params_.alpha);
    cv::log(scaled_, scaled_);
    cv::subtract(scaled_, log_sum_, crf_);
    cv::multiply(crf_, msr_[k], v_[k]);
    to_levels(v_[k], levels_[k]);
  }
  cv::merge(levels_, out);
}

std::string anchor_device_name() {
  return std::string("OpenCV ") + CV_VERSION + " CPU, " + std::to_string(cv::getNumThreads()) + " threads";
}

}  // namespace aquavis::bench
