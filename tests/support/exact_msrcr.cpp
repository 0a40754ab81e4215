#include "support/exact_msrcr.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

namespace aquavis::test {
namespace {

// Blurs every row of m (rows x n) with the exact Gaussian over the reflect-101 periodic extension.
cv::Mat blur_rows(const cv::Mat& m, double sigma) {
  const int rows = m.rows, n = m.cols;
  if (n == 1) return m.clone();
  const int period = 2 * (n - 1);
  cv::Mat ext(rows, period, CV_64F);
  for (int y = 0; y < rows; ++y)
    for (int j = 0; j < period; ++j) ext.at<double>(y, j) = m.at<double>(y, j < n ? j : period - j);
  cv::Mat spectrum;
  cv::dft(ext, spectrum, cv::DFT_ROWS | cv::DFT_COMPLEX_OUTPUT);
  const double pi = 3.14159265358979323846;
  for (int k = 0; k < period; ++k) {
    const double f = double(std::min(k, period - k)) / period;
    const double g = std::exp(-2.0 * pi * pi * sigma * sigma * f * f);
    for (int y = 0; y < rows; ++y) spectrum.at<cv::Vec2d>(y, k) *= g;
  }
  cv::Mat back;
  cv::idft(spectrum, back, cv::DFT_ROWS | cv::DFT_SCALE | cv::DFT_REAL_OUTPUT);
  return back.colRange(0, n).clone();
}

}  // namespace

std::vector<double> exact_gaussian(const std::vector<double>& plane, int w, int h, double sigma) {
  cv::Mat m(h, w, CV_64F, const_cast<double*>(plane.data()));
  cv::Mat rows = blur_rows(m, sigma);
  cv::Mat cols = blur_rows(rows.t(), sigma).t();
  std::vector<double> out(plane.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) out[std::size_t(y) * w + x] = cols.at<double>(y, x);
  return out;
}

HostImage exact_msrcr(const MsrcrParams& p, ConstImageView input) {
  const int w = input.desc.width, h = input.desc.height, in_c = input.desc.channels;
  const int C = (p.gray || in_c == 1) ? 1 : 3;
  const std::size_t n = std::size_t(w) * h;
  std::vector<std::vector<double>> I(static_cast<std::size_t>(C), std::vector<double>(n));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::uint8_t* px = input.row(y) + std::size_t(x) * in_c;
      for (int c = 0; c < C; ++c) {
        const int v = (C == 1 && in_c == 3) ? int((29u * px[0] + 150u * px[1] + 77u * px[2] + 128u) >> 8) : px[c];
        I[std::size_t(c)][std::size_t(y) * w + x] = v + 1.0;
      }
    }
  std::vector<std::vector<double>> v(static_cast<std::size_t>(C), std::vector<double>(n, 0.0));
  for (float s : p.sigmas) {
    const double sigma = p.sigma_reference_width > 0 ? double(s) * w / p.sigma_reference_width : double(s);
    for (int c = 0; c < C; ++c) {
      const auto blurred = exact_gaussian(I[std::size_t(c)], w, h, sigma);
      for (std::size_t i = 0; i < n; ++i)
        v[std::size_t(c)][i] += (std::log(I[std::size_t(c)][i]) - std::log(blurred[i])) / double(p.sigmas.size());
    }
  }
  if (C == 3)
    for (std::size_t i = 0; i < n; ++i) {
      const double sum = I[0][i] + I[1][i] + I[2][i];
      for (int c = 0; c < 3; ++c) v[std::size_t(c)][i] *= std::log(p.alpha * I[std::size_t(c)][i]) - std::log(sum);
    }
  HostImage out(ImageDesc{w, h, C, PixelFormat::u8});
  for (int c = 0; c < C; ++c) {
    const auto& vc = v[std::size_t(c)];
    double lo = 0, hi = 0;
    if (p.output == MsrcrOutput::balance) {
      std::vector<double> sorted = vc;
      std::sort(sorted.begin(), sorted.end());
      const std::size_t ilo = std::size_t(std::floor(double(n) * p.low_clip_percent / 100.0));
      const double ihi_d = std::ceil(double(n) * (1.0 - p.high_clip_percent / 100.0)) - 1.0;
      const std::size_t ihi = std::size_t(std::clamp(ihi_d, double(ilo), double(n - 1)));
      lo = sorted[std::min(ilo, n - 1)];
      hi = sorted[ihi];
    }
    for (std::size_t i = 0; i < n; ++i) {
      double level;
      if (p.output == MsrcrOutput::balance)
        level = hi > lo ? (std::clamp(vc[i], lo, hi) - lo) * 255.0 / (hi - lo) : 128.0;
      else
        level = p.gain * vc[i] + p.offset;
      out.bytes[i * std::size_t(C) + std::size_t(c)] = std::uint8_t(std::clamp(std::lround(level), 0L, 255L));
    }
  }
  return out;
}

}  // namespace aquavis::test
