// The CPU path computes exactly what reference/msrcr.cpp computes, bit for bit: the same operations in
// the same order per element. Only the loop structure differs: column passes run across a whole row at
// once (vectorised over x), row passes run as column passes on a transposed copy, planes and rows are
// spread over the cores with OpenMP, and hot loops are compiled for AVX-512/AVX2 with a portable default.
#include "cpu_msrcr.hpp"

#include <omp.h>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <cstring>

#include "aquavis/reference/msrcr_log.hpp"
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
  auto line = [&](long long i) {  // reflect101's modulo only at the borders
    return src + std::size_t(i >= 0 && i < rows ? int(i) : reflect101(i, rows)) * stride;
  };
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


// msr[i] = msr[i] + (ln I - ln max(blur, 1)): one scale of the retinex sum (msr starts at 0).
void accumulate_scale_scalar(const float* blur, const std::uint16_t* level, const float* ln_pixel, const float* ln_cell,
                             const float* inv_cell, float* msr, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const float b = std::max(blur[i], 1.0f);
    msr[i] = msr[i] + (ln_pixel[level[i]] - reference::msrcr_log(b, ln_cell, inv_cell));
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
// The same operations eight lanes at a time, table lookups as gathers. GCC 12 does not vectorise the
// scalar loop (it sees control flow in it); this halved the combine step at 640x480 (9.3 -> 4.9 ms, 2 threads).
__attribute__((target("avx2"))) void accumulate_scale_avx2(const float* blur, const std::uint16_t* level, const float* ln_pixel,
                                                           const float* ln_cell, const float* inv_cell, float* msr,
                                                           std::size_t n) {
  const __m256 one = _mm256_set1_ps(1.0f), ln2 = _mm256_set1_ps(AQV_LN2);
  const __m256i mant_mask = _mm256_set1_epi32(0x007fffff), one_bits = _mm256_set1_epi32(0x3f800000);
  const __m256i half_cell = _mm256_set1_epi32(1 << (22 - AQV_LOG_TABLE_BITS)), cell_mask = _mm256_set1_epi32(AQV_LOG_TABLE_SIZE - 1);
  const __m256 c0 = _mm256_set1_ps(-0.25f), c1 = _mm256_set1_ps(0.333333343f), c2 = _mm256_set1_ps(0.5f);
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256 b = _mm256_max_ps(_mm256_loadu_ps(blur + i), one);
    const __m256i bits = _mm256_castps_si256(b);
    const __m256i exponent = _mm256_sub_epi32(_mm256_srli_epi32(bits, 23), _mm256_set1_epi32(127));
    const __m256i cell = _mm256_and_si256(_mm256_srli_epi32(bits, 23 - AQV_LOG_TABLE_BITS), cell_mask);
    const __m256 m = _mm256_castsi256_ps(_mm256_or_si256(_mm256_and_si256(bits, mant_mask), one_bits));
    const __m256 centre = _mm256_castsi256_ps(
        _mm256_or_si256(_mm256_or_si256(one_bits, _mm256_slli_epi32(cell, 23 - AQV_LOG_TABLE_BITS)), half_cell));
    const __m256 t = _mm256_mul_ps(_mm256_sub_ps(m, centre), _mm256_i32gather_ps(inv_cell, cell, 4));
    __m256 p = c0;
    p = _mm256_add_ps(_mm256_mul_ps(p, t), c1);
    p = _mm256_sub_ps(_mm256_mul_ps(p, t), c2);
    p = _mm256_add_ps(_mm256_mul_ps(p, t), one);
    p = _mm256_mul_ps(p, t);
    const __m256 log_b = _mm256_add_ps(_mm256_mul_ps(_mm256_cvtepi32_ps(exponent), ln2),
                                       _mm256_add_ps(_mm256_i32gather_ps(ln_cell, cell, 4), p));
    const __m256i lv = _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(level + i)));
    const __m256 term = _mm256_sub_ps(_mm256_i32gather_ps(ln_pixel, lv, 4), log_b);
    _mm256_storeu_ps(msr + i, _mm256_add_ps(_mm256_loadu_ps(msr + i), term));
  }
  accumulate_scale_scalar(blur + i, level + i, ln_pixel, ln_cell, inv_cell, msr + i, n - i);
}
#endif

void accumulate_scale(const float* blur, const std::uint16_t* level, const float* ln_pixel, const float* ln_cell,
                      const float* inv_cell, float* msr, std::size_t n) {
#if defined(__x86_64__) && defined(__GNUC__)
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2) return accumulate_scale_avx2(blur, level, ln_pixel, ln_cell, inv_cell, msr, n);
#endif
  accumulate_scale_scalar(blur, level, ln_pixel, ln_cell, inv_cell, msr, n);
}

// v = msr / S, times the colour restoration when sum_levels is given; and the balance bin of v.
AQV_MULTIVERSION
void finish_retinex(float* v, const std::uint16_t* level, const std::uint16_t* sum_levels, float inv_scales,
                    const float* ln_alpha_pixel, const float* ln_sum, std::uint32_t* bins, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const float msr = v[i] * inv_scales;
    const float value = sum_levels ? (ln_alpha_pixel[level[i]] - ln_sum[sum_levels[i]]) * msr : msr;
    v[i] = value;
    bins[i] = reference::balance_bin(value);
  }
}

void sum_levels(const std::uint16_t* levels, std::size_t n, std::uint16_t* out) {
  for (std::size_t i = 0; i < n; ++i) out[i] = std::uint16_t(levels[i] + levels[n + i] + levels[2 * n + i]);
}

}  // namespace

MsrcrRunner::MsrcrRunner(reference::MsrcrPlan plan) : plan_(std::move(plan)) {
  const std::size_t n = std::size_t(plan_.width) * std::size_t(plan_.height);
  levels_.resize(std::size_t(plan_.out_channels) * n);
  blurred_.resize(std::size_t(plan_.planes()) * n);
  retinex_.resize(std::size_t(plan_.out_channels) * n);
  bins_.resize(std::size_t(plan_.out_channels) * n);
  if (plan_.out_channels == 3) sum_levels_.resize(n);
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
  const int C = plan_.out_channels, S = plan_.scales();
  const std::size_t n = std::size_t(plan_.width) * std::size_t(plan_.height);
  const auto& t = plan_.tables;
  const bool colour = C == 3, balance = plan_.params.output == MsrcrOutput::balance;
  if (colour) sum_levels(levels_.data(), n, sum_levels_.data());
  const std::size_t bins = AQV_MSRCR_HIST_BINS;
  int threads = 1;
  // Pixel ranges per thread; per element the operations are the reference's, in its order. Each thread
  // also counts its bins, so the histogram needs no serial pass (it was 1.5 ms of 2.5 at 640x480).
#pragma omp parallel
  {
    const int me = omp_get_thread_num();
#pragma omp single
    {
      threads = omp_get_num_threads();
      partial_histograms_.assign(std::size_t(threads) * std::size_t(C) * bins, 0u);
    }
    const std::size_t begin = n * std::size_t(me) / std::size_t(threads), end = n * std::size_t(me + 1) / std::size_t(threads);
    for (int c = 0; c < C; ++c) {
      float* v = retinex_.data() + std::size_t(c) * n + begin;
      const std::uint16_t* level = levels_.data() + std::size_t(c) * n + begin;
      std::fill(v, v + (end - begin), 0.0f);
      for (int s = 0; s < S; ++s)
        accumulate_scale(blurred_.data() + std::size_t(c * S + s) * n + begin, level, t.ln_pixel.data(), t.ln_cell.data(),
                         t.inv_cell.data(), v, end - begin);
      std::uint32_t* bin = bins_.data() + std::size_t(c) * n + begin;
      finish_retinex(v, level, colour ? sum_levels_.data() + begin : nullptr, plan_.inv_scales, t.ln_alpha_pixel.data(),
                     t.ln_sum.data(), bin, end - begin);
      if (balance) {
        std::uint32_t* histogram = partial_histograms_.data() + (std::size_t(me) * std::size_t(C) + std::size_t(c)) * bins;
        for (std::size_t i = 0; i < end - begin; ++i) ++histogram[bin[i]];
      }
    }
#pragma omp barrier
    if (balance) {
#pragma omp for schedule(static)
      for (std::size_t i = 0; i < std::size_t(C) * bins; ++i) {
        std::uint32_t total = 0;
        for (int k = 0; k < threads; ++k) total += partial_histograms_[std::size_t(k) * std::size_t(C) * bins + i];
        partial_histograms_[i] = total;  // thread 0's slice becomes the merged histogram
      }
    }
  }
}

void MsrcrRunner::write_output(ImageView output) {
  const int w = plan_.width, h = plan_.height, C = plan_.out_channels;
  const std::size_t n = std::size_t(w) * std::size_t(h);
  const bool balance = plan_.params.output == MsrcrOutput::balance;
  bounds_.assign(balance ? std::size_t(2 * C) : 0, 0u);
  for (int c = 0; balance && c < C; ++c) {
    const std::span<const std::uint32_t> histogram(partial_histograms_.data() + std::size_t(c) * AQV_MSRCR_HIST_BINS,
                                                   AQV_MSRCR_HIST_BINS);
    const auto b = reference::balance_bounds(histogram, plan_.rank_lo, plan_.rank_hi);
    bounds_[std::size_t(2 * c)] = b[0];
    bounds_[std::size_t(2 * c + 1)] = b[1];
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
