// The CPU path computes exactly what reference/msrcr.cpp computes, bit for bit: the same operations in
// the same order per element. Only the loop structure differs: column passes run across a whole row at
// once (vectorised over x), row passes run as column passes on a transposed copy, planes and rows are
// spread over the cores with OpenMP, and hot loops are compiled for AVX-512/AVX2 with a portable default.
#include "cpu_msrcr.hpp"

#include <omp.h>

#include <algorithm>
#include <cstring>

#include "msrcr_constants.h"

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define AQV_MULTIVERSION __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define AQV_MULTIVERSION
#endif

namespace aquavis::cpu {
namespace {

using reference::BoxPass;
using reference::reflect101;

// One extended-box pass along the columns of a rows x cols plane (src -> dst), all columns at once.
AQV_MULTIVERSION
void column_pass(const float* src, float* dst, int cols, int rows, const BoxPass& pass, float* sum) {
  const int r = pass.radius;
  const float a = pass.end_weight, inv = pass.inv_weight;
  const std::size_t stride = std::size_t(cols);
  auto line = [&](long long i) { return src + std::size_t(reflect101(i, rows)) * stride; };
  for (int x = 0; x < cols; ++x) sum[x] = 0.0f;
  for (long long j = -r; j <= r; ++j) {
    const float* row = line(j);
    for (int x = 0; x < cols; ++x) sum[x] = sum[x] + row[x];
  }
  for (int y = 0; y < rows; ++y) {
    const float* leaving = line(y - r - 1LL);
    const float* beyond = line(y + r + 1LL);
    float* out = dst + std::size_t(y) * stride;
    if (y > 0) {
      const float* entering = line(y + r);
      for (int x = 0; x < cols; ++x) {
        float s = sum[x] + entering[x];
        s = s - leaving[x];
        sum[x] = s;
        out[x] = (s + a * (leaving[x] + beyond[x])) * inv;
      }
    } else {
      for (int x = 0; x < cols; ++x) out[x] = (sum[x] + a * (leaving[x] + beyond[x])) * inv;
    }
  }
}

// Cache-blocked transpose of a rows x cols plane into cols x rows.
AQV_MULTIVERSION
void transpose(const float* src, float* dst, int cols, int rows) {
  constexpr int block = 32;
  for (int y0 = 0; y0 < rows; y0 += block)
    for (int x0 = 0; x0 < cols; x0 += block) {
      const int y1 = std::min(rows, y0 + block), x1 = std::min(cols, x0 + block);
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) dst[std::size_t(x) * std::size_t(rows) + std::size_t(y)] = src[std::size_t(y) * std::size_t(cols) + std::size_t(x)];
    }
}

}  // namespace

MsrcrRunner::MsrcrRunner(reference::MsrcrPlan plan) : plan_(std::move(plan)) {
  const std::size_t n = std::size_t(plan_.width) * std::size_t(plan_.height);
  levels_.resize(std::size_t(plan_.out_channels) * n);
  blurred_.resize(std::size_t(plan_.planes()) * n);
  retinex_.resize(std::size_t(plan_.out_channels) * n);
  bins_.resize(std::size_t(plan_.out_channels) * n);
}

void MsrcrRunner::run(ConstImageView input, ImageView output) {
  load_levels(input);
  blur_planes();
  combine();
  write_output(output);
}

void MsrcrRunner::load_levels(ConstImageView input) {
  const int w = plan_.width, h = plan_.height, C = plan_.out_channels, in_c = plan_.in_channels;
  const std::size_t n = std::size_t(w) * std::size_t(h);
#pragma omp parallel for schedule(static)
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* row = input.row(y);
    const std::size_t base = std::size_t(y) * std::size_t(w);
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < C; ++c) {
        const std::uint8_t p = (C == 1 && in_c == 3) ? reference::gray_of_bgr(row[3 * x], row[3 * x + 1], row[3 * x + 2])
                                                     : row[in_c * x + c];
        levels_[std::size_t(c) * n + base + std::size_t(x)] = std::uint16_t(p + 1);
      }
  }
}

void MsrcrRunner::blur_planes() {
  const int w = plan_.width, h = plan_.height, S = plan_.scales();
  const std::size_t n = std::size_t(w) * std::size_t(h);
#pragma omp parallel
  {
    std::vector<float> a(n), b(n), sum(std::size_t(std::max(w, h)));
#pragma omp for schedule(dynamic)
    for (int p = 0; p < plan_.planes(); ++p) {
      const int c = p / S, s = p % S;
      const auto& passes = plan_.passes[std::size_t(s)];
      const std::uint16_t* level = levels_.data() + std::size_t(c) * n;
      for (std::size_t i = 0; i < n; ++i) a[i] = float(level[i]);
      for (const auto& pass : passes) { column_pass(a.data(), b.data(), w, h, pass, sum.data()); std::swap(a, b); }
      transpose(a.data(), b.data(), w, h);
      std::swap(a, b);
      for (const auto& pass : passes) { column_pass(a.data(), b.data(), h, w, pass, sum.data()); std::swap(a, b); }
      transpose(a.data(), blurred_.data() + std::size_t(p) * n, h, w);
    }
  }
}

void MsrcrRunner::combine() {
  const int w = plan_.width, h = plan_.height, C = plan_.out_channels, S = plan_.scales();
  const std::size_t n = std::size_t(w) * std::size_t(h);
  const auto& t = plan_.tables;
#pragma omp parallel for schedule(static)
  for (int y = 0; y < h; ++y) {
    for (std::size_t i = std::size_t(y) * std::size_t(w), end = i + std::size_t(w); i < end; ++i) {
      std::uint32_t sum_levels = 0;
      for (int c = 0; c < C; ++c) sum_levels += levels_[std::size_t(c) * n + i];
      for (int c = 0; c < C; ++c) {
        const std::uint32_t l = levels_[std::size_t(c) * n + i];
        float msr = 0.0f;
        for (int s = 0; s < S; ++s) {
          const float blur = std::max(blurred_[std::size_t(c * S + s) * n + i], 1.0f);
          msr = msr + (t.ln_pixel[l] - reference::msrcr_log(blur, t));
        }
        msr = msr * plan_.inv_scales;
        const float v = C == 3 ? (t.ln_alpha_pixel[l] - t.ln_sum[sum_levels]) * msr : msr;
        retinex_[std::size_t(c) * n + i] = v;
        bins_[std::size_t(c) * n + i] = reference::balance_bin(v);
      }
    }
  }
}

void MsrcrRunner::write_output(ImageView output) {
  const int w = plan_.width, h = plan_.height, C = plan_.out_channels;
  const std::size_t n = std::size_t(w) * std::size_t(h);
  const bool balance = plan_.params.output == MsrcrOutput::balance;
  bounds_.assign(balance ? std::size_t(2 * C) : 0, 0u);
  if (balance) {
    for (int c = 0; c < C; ++c) {
      std::vector<std::uint32_t> histogram(AQV_MSRCR_HIST_BINS, 0u);
      const std::uint32_t* bins = bins_.data() + std::size_t(c) * n;
      for (std::size_t i = 0; i < n; ++i) ++histogram[bins[i]];
      const auto b = reference::balance_bounds(histogram, plan_.rank_lo, plan_.rank_hi);
      bounds_[std::size_t(2 * c)] = b[0];
      bounds_[std::size_t(2 * c + 1)] = b[1];
    }
  }
#pragma omp parallel for schedule(static)
  for (int y = 0; y < h; ++y) {
    std::uint8_t* row = output.row(y);
    for (int c = 0; c < C; ++c) {
      const std::size_t base = std::size_t(c) * n + std::size_t(y) * std::size_t(w);
      for (int x = 0; x < w; ++x)
        row[C * x + c] = balance ? reference::balance_level(bins_[base + std::size_t(x)], bounds_[std::size_t(2 * c)],
                                                            bounds_[std::size_t(2 * c + 1)])
                                 : reference::gain_offset_level(retinex_[base + std::size_t(x)], plan_.params.gain,
                                                                plan_.params.offset);
    }
  }
}

}  // namespace aquavis::cpu
