// The CPU path computes exactly what reference/msrcr.cpp computes, bit for bit: the same operations in
// the same order per element. Only the loop structure differs: column passes run across a whole row at
// once (vectorised over x), row passes run as column passes on a transposed copy, planes and pixel
// chunks are spread over the cores by oneTBB (cpu_threads.hpp), and hot loops are compiled for
// AVX-512/AVX2 with a portable default.
//
// One frame is two parallel steps. Step 1 is a task group of the C*S plane blurs (each loads its
// channel straight from the input); the blur that completes a channel's inputs spawns that channel's
// combine chunks into the group, so the cores combine channel 0 while channel 2's last planes are still
// blurring (9 planes on 2 cores left one idle for a ninth of the blur). Between the steps the caller
// merges the histograms and finds the bounds; step 2 writes the output rows. Before: four OpenMP
// regions per frame.
#include "cpu_msrcr.hpp"

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <cstring>

#include "aquavis/reference/msrcr_log.hpp"
#include "aquavis/ops/msrcr.hpp"
#include "cpu_device.hpp"
#include "cpu_threads.hpp"
#include "msrcr_constants.h"

// Not under ThreadSanitizer: the clones' ifunc resolver runs at relocation time, before TSan's run time
// is up, and its instrumented code crashes the process before main.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_THREAD__)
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
void transpose_scalar(const float* src, float* dst, int cols, int rows) {
  constexpr int block = 32;
  for (int y0 = 0; y0 < rows; y0 += block)
    for (int x0 = 0; x0 < cols; x0 += block) {
      const int y1 = std::min(rows, y0 + block), x1 = std::min(cols, x0 + block);
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) dst[std::size_t(x) * std::size_t(rows) + std::size_t(y)] = src[std::size_t(y) * std::size_t(cols) + std::size_t(x)];
    }
}

#if defined(__x86_64__) && defined(__GNUC__)
// The same in 8x8 tiles transposed in registers (GCC does not vectorise the scalar loop's strided
// stores): 17% -> ~6% of a one-thread 320x240 frame. Pure data movement, so exact.
__attribute__((target("avx2"))) void transpose_avx2(const float* src, float* dst, int cols, int rows) {
  const std::size_t C = std::size_t(cols), R = std::size_t(rows);
  const int rows8 = rows / 8 * 8, cols8 = cols / 8 * 8;
  for (int y0 = 0; y0 < rows8; y0 += 8)
    for (int x0 = 0; x0 < cols8; x0 += 8) {
      const float* s = src + std::size_t(y0) * C + std::size_t(x0);
      __m256 r0 = _mm256_loadu_ps(s), r1 = _mm256_loadu_ps(s + C), r2 = _mm256_loadu_ps(s + 2 * C),
             r3 = _mm256_loadu_ps(s + 3 * C), r4 = _mm256_loadu_ps(s + 4 * C), r5 = _mm256_loadu_ps(s + 5 * C),
             r6 = _mm256_loadu_ps(s + 6 * C), r7 = _mm256_loadu_ps(s + 7 * C);
      const __m256 t0 = _mm256_unpacklo_ps(r0, r1), t1 = _mm256_unpackhi_ps(r0, r1), t2 = _mm256_unpacklo_ps(r2, r3),
                   t3 = _mm256_unpackhi_ps(r2, r3), t4 = _mm256_unpacklo_ps(r4, r5), t5 = _mm256_unpackhi_ps(r4, r5),
                   t6 = _mm256_unpacklo_ps(r6, r7), t7 = _mm256_unpackhi_ps(r6, r7);
      const __m256 u0 = _mm256_shuffle_ps(t0, t2, 0x44), u1 = _mm256_shuffle_ps(t0, t2, 0xee),
                   u2 = _mm256_shuffle_ps(t1, t3, 0x44), u3 = _mm256_shuffle_ps(t1, t3, 0xee),
                   u4 = _mm256_shuffle_ps(t4, t6, 0x44), u5 = _mm256_shuffle_ps(t4, t6, 0xee),
                   u6 = _mm256_shuffle_ps(t5, t7, 0x44), u7 = _mm256_shuffle_ps(t5, t7, 0xee);
      r0 = _mm256_permute2f128_ps(u0, u4, 0x20);
      r1 = _mm256_permute2f128_ps(u1, u5, 0x20);
      r2 = _mm256_permute2f128_ps(u2, u6, 0x20);
      r3 = _mm256_permute2f128_ps(u3, u7, 0x20);
      r4 = _mm256_permute2f128_ps(u0, u4, 0x31);
      r5 = _mm256_permute2f128_ps(u1, u5, 0x31);
      r6 = _mm256_permute2f128_ps(u2, u6, 0x31);
      r7 = _mm256_permute2f128_ps(u3, u7, 0x31);
      float* d = dst + std::size_t(x0) * R + std::size_t(y0);
      _mm256_storeu_ps(d, r0);
      _mm256_storeu_ps(d + R, r1);
      _mm256_storeu_ps(d + 2 * R, r2);
      _mm256_storeu_ps(d + 3 * R, r3);
      _mm256_storeu_ps(d + 4 * R, r4);
      _mm256_storeu_ps(d + 5 * R, r5);
      _mm256_storeu_ps(d + 6 * R, r6);
      _mm256_storeu_ps(d + 7 * R, r7);
    }
  // The right and bottom edges that do not fill a tile.
  for (int y = 0; y < rows; ++y)
    for (int x = y < rows8 ? cols8 : 0; x < cols; ++x) dst[std::size_t(x) * R + std::size_t(y)] = src[std::size_t(y) * C + std::size_t(x)];
}
#endif

void transpose(const float* src, float* dst, int cols, int rows) {
#if defined(__x86_64__) && defined(__GNUC__)
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2) return transpose_avx2(src, dst, cols, rows);
#endif
  transpose_scalar(src, dst, cols, rows);
}

// msr[i] = msr[i] + (ln I - ln max(blur, 1)): one scale of the retinex sum. The first scale stores the
// term instead of adding it to a zeroed msr: 0 + t == t bit for bit because t is never -0 (t = x - y
// with x = ln I >= +0 and y = ln max(blur, 1) > 0). ln_level[i] = ln_pixel[level[i]], looked up once
// per chunk instead of once per scale.
void accumulate_scale_scalar(const float* blur, const float* ln_level, const float* ln_cell, const float* inv_cell,
                             float* msr, std::size_t n, bool first) {
  for (std::size_t i = 0; i < n; ++i) {
    const float b = std::max(blur[i], 1.0f);
    const float term = ln_level[i] - reference::msrcr_log(b, ln_cell, inv_cell);
    msr[i] = first ? term : msr[i] + term;
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
// The same operations eight lanes at a time, table lookups as gathers. GCC 12 does not vectorise the
// scalar loop (it sees control flow in it); this halved the combine step at 640x480 (9.3 -> 4.9 ms, 2 threads).
__attribute__((target("avx2"))) void accumulate_scale_avx2(const float* blur, const float* ln_level, const float* ln_cell,
                                                           const float* inv_cell, float* msr, std::size_t n, bool first) {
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
    const __m256 term = _mm256_sub_ps(_mm256_loadu_ps(ln_level + i), log_b);
    _mm256_storeu_ps(msr + i, first ? term : _mm256_add_ps(_mm256_loadu_ps(msr + i), term));
  }
  accumulate_scale_scalar(blur + i, ln_level + i, ln_cell, inv_cell, msr + i, n - i, first);
}
#endif

void accumulate_scale(const float* blur, const float* ln_level, const float* ln_cell, const float* inv_cell, float* msr,
                      std::size_t n, bool first) {
#if defined(__x86_64__) && defined(__GNUC__)
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2) return accumulate_scale_avx2(blur, ln_level, ln_cell, inv_cell, msr, n, first);
#endif
  accumulate_scale_scalar(blur, ln_level, ln_cell, inv_cell, msr, n, first);
}

AQV_MULTIVERSION
void look_up_ln_level(const std::uint16_t* level, const float* ln_pixel, float* ln_level, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) ln_level[i] = ln_pixel[level[i]];
}

// I = pixel + 1 of channel c of a row, as float and (when level is given) as an integer.
AQV_MULTIVERSION
void load_row(const std::uint8_t* row, int in_channels, int c, int w, float* intensity, std::uint16_t* level) {
  if (in_channels == 3) {
    for (int x = 0; x < w; ++x) intensity[x] = float(row[3 * x + c] + 1);
    if (level)
      for (int x = 0; x < w; ++x) level[x] = std::uint16_t(row[3 * x + c] + 1);
  } else {
    for (int x = 0; x < w; ++x) intensity[x] = float(row[x] + 1);
    if (level)
      for (int x = 0; x < w; ++x) level[x] = std::uint16_t(row[x] + 1);
  }
}

AQV_MULTIVERSION
void load_grey_row(const std::uint8_t* row, int w, float* intensity, std::uint16_t* level) {
  for (int x = 0; x < w; ++x) {
    const std::uint8_t p = reference::gray_of_bgr(row[3 * x], row[3 * x + 1], row[3 * x + 2]);
    intensity[x] = float(p + 1);
    if (level) level[x] = std::uint16_t(p + 1);
  }
}

// v = msr / S, times the colour restoration when sum_levels is given; and the balance bin of v.
AQV_MULTIVERSION
void finish_retinex(float* v, const std::uint16_t* level, const std::uint16_t* sum_levels, float inv_scales,
                    const float* ln_alpha_pixel, const float* ln_sum, std::uint16_t* bins, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const float msr = v[i] * inv_scales;
    const float value = sum_levels ? (ln_alpha_pixel[level[i]] - ln_sum[sum_levels[i]]) * msr : msr;
    v[i] = value;
    bins[i] = std::uint16_t(reference::balance_bin(value));
  }
}

AQV_MULTIVERSION
void sum_levels(const std::uint16_t* levels, std::size_t n, std::size_t count, std::uint16_t* out) {
  for (std::size_t i = 0; i < count; ++i) out[i] = std::uint16_t(levels[i] + levels[n + i] + levels[2 * n + i]);
}

// Counts bins[0, n) into histogram and widens [lowest, highest] to the bins seen.
void count_bins(const std::uint16_t* bins, std::size_t n, std::uint32_t* histogram, std::uint32_t& lowest,
                std::uint32_t& highest) {
  std::uint32_t lo = lowest, hi = highest;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t q = bins[i];
    ++histogram[q];
    lo = std::min(lo, q);
    hi = std::max(hi, q);
  }
  lowest = lo;
  highest = hi;
}

constexpr std::size_t hist_bins = AQV_MSRCR_HIST_BINS;
// Pixels per combine task: 32 KB of floats per plane stays in L1/L2 through the S accumulations.
constexpr std::size_t combine_chunk_pixels = 8192;
constexpr int rows_per_write_task = 16;
constexpr std::uint32_t no_bin = 0xffffffffu;

}  // namespace

MsrcrRunner::MsrcrRunner(reference::MsrcrPlan plan, Arena& arena, MemoryBudget& memory)
    : plan_(std::move(plan)), arena_(arena), scratch_([this] { return make_scratch(); }) {
  const int w = plan_.width, h = plan_.height, C = plan_.out_channels;
  const std::size_t n = std::size_t(w) * std::size_t(h);
  // levels, blurred planes, retinex and bins, then each thread's two blur planes.
  const std::uint64_t bytes = std::uint64_t(n) * (std::uint64_t(C) * 2 + std::uint64_t(plan_.planes()) * 4 + std::uint64_t(C) * 4 +
                                                  std::uint64_t(C) * 2 + std::uint64_t(arena_.threads()) * 8);
  memory_ = memory.reserve(bytes, "MSRCR of a " + std::to_string(w) + "x" + std::to_string(h) + " image (" +
                                      std::to_string(plan_.planes()) + " blurred planes)");
  levels_.resize(std::size_t(C) * n);
  blurred_.resize(std::size_t(plan_.planes()) * n);
  retinex_.resize(std::size_t(C) * n);
  bins_.resize(std::size_t(C) * n);
  if (plan_.params.output == MsrcrOutput::balance) {
    merged_.resize(std::size_t(C) * hist_bins);
    level_of_bin_.resize(std::size_t(C) * hist_bins);
  }
}

MsrcrRunner::Scratch MsrcrRunner::make_scratch() const {
  const int w = plan_.width, h = plan_.height, C = plan_.out_channels;
  const std::size_t n = std::size_t(w) * std::size_t(h);
  Scratch s;
  s.a.resize(n);
  s.b.resize(n);
  s.sum.resize(std::size_t(std::max(w, h)));
  s.ln_level.resize(std::min(n, combine_chunk_pixels));
  if (C == 3) s.sum_levels.resize(std::min(n, combine_chunk_pixels));
  if (plan_.params.output == MsrcrOutput::balance) s.histogram.resize(std::size_t(C) * hist_bins);
  s.lowest.fill(no_bin);
  s.highest.fill(0);
  return s;
}

int MsrcrRunner::combine_chunks() const {
  const std::size_t n = std::size_t(plan_.width) * std::size_t(plan_.height);
  return int((n + combine_chunk_pixels - 1) / combine_chunk_pixels);
}

void MsrcrRunner::run(ConstImageView input, ImageView output) {
  const int C = plan_.out_channels, P = plan_.planes();
  // A channel's combine needs its S blurred planes and, in colour, the levels of every channel (their
  // sum enters each channel's colour restoration).
  for (int c = 0; c < C; ++c)
    inputs_pending_[std::size_t(c)].store(plan_.scales() + (C == 3 ? C : 0), std::memory_order_relaxed);
  arena_.tbb().execute([&] {
    tbb::task_group group;
    // Spawned last to first: the caller pops its own tasks newest first, so it blurs in the order
    // s = 0 of every channel (the levels), then s = 1, ...; thieves take the oldest, from the end.
    for (int p = P - 1; p >= 0; --p) group.run([this, input, p, &group] { blur_plane(input, p, group); });
    group.wait();
  });
  if (plan_.params.output == MsrcrOutput::balance) merge_histograms();
  else bounds_.clear();
  const int h = plan_.height;
  run_tasks(arena_, (h + rows_per_write_task - 1) / rows_per_write_task, [&](int task) {
    write_rows(output, task * rows_per_write_task, std::min(h, (task + 1) * rows_per_write_task));
  });
}

void MsrcrRunner::input_ready(int channel, tbb::task_group& group) {
  if (inputs_pending_[std::size_t(channel)].fetch_sub(1, std::memory_order_acq_rel) != 1) return;
  for (int chunk = 0; chunk < combine_chunks(); ++chunk)
    group.run([this, channel, chunk] { combine_chunk(channel, chunk, scratch_.local()); });
}

void MsrcrRunner::blur_plane(ConstImageView input, int plane, tbb::task_group& group) {
  const int w = plan_.width, h = plan_.height, C = plan_.out_channels, in_c = plan_.in_channels;
  const int c = plane % C, s = plane / C;
  const std::size_t n = std::size_t(w) * std::size_t(h);
  Scratch& scratch = scratch_.local();
  float* a = scratch.a.data();
  float* b = scratch.b.data();
  std::uint16_t* level = levels_.data() + std::size_t(c) * n;
  // Was one loop for every layout, with its branches per pixel: 12% of a one-thread 320x240 frame.
  for (int y = 0; y < h; ++y) {
    const std::size_t base = std::size_t(y) * std::size_t(w);
    std::uint16_t* level_row = s == 0 ? level + base : nullptr;
    if (C == 1 && in_c == 3) load_grey_row(input.row(y), w, a + base, level_row);
    else load_row(input.row(y), in_c, c, w, a + base, level_row);
  }
  if (s == 0 && C == 3)
    for (int other = 0; other < C; ++other) input_ready(other, group);
  const auto& passes = plan_.passes[std::size_t(s)];
  for (const auto& pass : passes) { column_pass(a, b, w, h, pass, scratch.sum.data()); std::swap(a, b); }
  transpose(a, b, w, h);
  std::swap(a, b);
  for (const auto& pass : passes) { column_pass(a, b, h, w, pass, scratch.sum.data()); std::swap(a, b); }
  transpose(a, blurred_.data() + std::size_t(c * plan_.scales() + s) * n, h, w);
  input_ready(c, group);
}

void MsrcrRunner::combine_chunk(int c, int chunk, Scratch& scratch) {
  const int C = plan_.out_channels, S = plan_.scales();
  const std::size_t n = std::size_t(plan_.width) * std::size_t(plan_.height);
  const std::size_t begin = std::size_t(chunk) * combine_chunk_pixels, end = std::min(n, begin + combine_chunk_pixels);
  const std::size_t count = end - begin;
  const auto& t = plan_.tables;
  const bool colour = C == 3;
  // Per element the operations are the reference's, in its order.
  float* v = retinex_.data() + std::size_t(c) * n + begin;
  const std::uint16_t* level = levels_.data() + std::size_t(c) * n + begin;
  float* ln_level = scratch.ln_level.data();
  look_up_ln_level(level, t.ln_pixel.data(), ln_level, count);
  for (int s = 0; s < S; ++s)
    accumulate_scale(blurred_.data() + std::size_t(c * S + s) * n + begin, ln_level, t.ln_cell.data(), t.inv_cell.data(),
                     v, count, s == 0);
  if (colour) sum_levels(levels_.data() + begin, n, count, scratch.sum_levels.data());
  std::uint16_t* bin = bins_.data() + std::size_t(c) * n + begin;
  finish_retinex(v, level, colour ? scratch.sum_levels.data() : nullptr, plan_.inv_scales, t.ln_alpha_pixel.data(),
                 t.ln_sum.data(), bin, count);
  // Each thread counts into its own histogram, so the histogram needs no serial pass over the
  // pixels (it was 1.5 ms of 2.5 at 640x480); only the touched bins are merged and zeroed afterwards.
  if (plan_.params.output == MsrcrOutput::balance)
    count_bins(bin, count, scratch.histogram.data() + std::size_t(c) * hist_bins, scratch.lowest[std::size_t(c)],
               scratch.highest[std::size_t(c)]);
}

void MsrcrRunner::merge_histograms() {
  const int C = plan_.out_channels;
  const std::size_t n = std::size_t(plan_.width) * std::size_t(plan_.height);
  bounds_.assign(std::size_t(2 * C), 0u);
  for (int c = 0; c < C; ++c) {
    const std::size_t cc = std::size_t(c);
    std::uint32_t first = no_bin, last = 0;
    for (const Scratch& s : scratch_)
      if (s.lowest[cc] <= s.highest[cc]) {
        first = std::min(first, s.lowest[cc]);
        last = std::max(last, s.highest[cc]);
      }
    std::uint32_t* merged = merged_.data() + cc * hist_bins;
    std::fill(merged + first, merged + last + 1, 0u);
    for (Scratch& s : scratch_) {
      if (s.lowest[cc] > s.highest[cc]) continue;
      std::uint32_t* histogram = s.histogram.data() + cc * hist_bins;
      for (std::uint32_t q = s.lowest[cc]; q <= s.highest[cc]; ++q) {
        merged[q] += histogram[q];
        histogram[q] = 0;
      }
      s.lowest[cc] = no_bin;
      s.highest[cc] = 0;
    }
    // Every bin outside [first, last] is empty, so the reference's scan over that span alone finds the
    // same bounds (the cumulative count is 0 before it and reaches every rank inside it).
    const auto b = reference::balance_bounds(std::span<const std::uint32_t>(merged + first, last - first + 1),
                                             plan_.rank_lo, plan_.rank_hi);
    const std::uint32_t lo = b[0] + first, hi = b[1] + first;
    bounds_[2 * cc] = lo;
    bounds_[2 * cc + 1] = hi;
    // The output level of each bin in [lo, hi] (the rest clamp to its ends), once per bin rather than an
    // integer division per pixel; for a wide range the pixels keep their own divisions.
    if (std::size_t(hi - lo) < n / 2)
      for (std::uint32_t q = lo; q <= hi; ++q) level_of_bin_[cc * hist_bins + (q - lo)] = reference::balance_level(q, lo, hi);
  }
}

void MsrcrRunner::write_rows(ImageView output, int first_row, int end_row) {
  const int w = plan_.width, C = plan_.out_channels;
  const std::size_t n = std::size_t(w) * std::size_t(plan_.height);
  const bool balance = plan_.params.output == MsrcrOutput::balance;
  for (int y = first_row; y < end_row; ++y) {
    std::uint8_t* row = output.row(y);
    for (int c = 0; c < C; ++c) {
      const std::size_t base = std::size_t(c) * n + std::size_t(y) * std::size_t(w);
      if (!balance) {
        const float* v = retinex_.data() + base;
        for (int x = 0; x < w; ++x)
          row[C * x + c] = reference::gain_offset_level(v[x], plan_.params.gain, plan_.params.offset);
        continue;
      }
      const std::uint16_t* bin = bins_.data() + base;
      const std::uint32_t lo = bounds_[std::size_t(2 * c)], hi = bounds_[std::size_t(2 * c + 1)];
      if (std::size_t(hi - lo) < n / 2) {
        const std::uint8_t* level = level_of_bin_.data() + std::size_t(c) * hist_bins;
        for (int x = 0; x < w; ++x) row[C * x + c] = level[std::clamp<std::uint32_t>(bin[x], lo, hi) - lo];
      } else {
        for (int x = 0; x < w; ++x) row[C * x + c] = reference::balance_level(bin[x], lo, hi);
      }
    }
  }
}

namespace {

class CpuMsrcr final : public Msrcr {
 public:
  CpuMsrcr(CpuDevice& device, const Spec& spec)
      : runner_(reference::plan_msrcr(spec.params, spec.input.width, spec.input.height, spec.input.channels), device.arena(),
                device.memory()) {}
  void enqueue_read_intermediates(Stream&, std::vector<float>& blurred, std::vector<float>& retinex,
                                  std::vector<std::uint32_t>& bounds) override {
    blurred = runner_.blurred();
    retinex = runner_.retinex();
    bounds = runner_.bounds();
  }
  ImageDesc input_desc() const override { return runner_.plan().input_desc(); }
  ImageDesc output_desc() const override { return runner_.plan().output_desc(); }

 protected:
  void record(Stream&, const DeviceImage& src, DeviceImage& dst) override {
    runner_.run(as_cpu(src).pixels.view(), as_cpu(dst).pixels.view());
  }

 private:
  MsrcrRunner runner_;
};

}  // namespace

std::unique_ptr<Msrcr> make(CpuDevice& device, const Msrcr::Spec& spec) { return std::make_unique<CpuMsrcr>(device, spec); }

}  // namespace aquavis::cpu
