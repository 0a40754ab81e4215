#include "aquavis/reference/msrcr.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "aquavis/error.hpp"
#include "aquavis/reference/msrcr_log.hpp"
#include "msrcr_constants.h"

namespace aquavis::reference {

MsrcrTables make_msrcr_tables(float alpha) {
  MsrcrTables t;
  for (int i = 0; i < AQV_LOG_TABLE_SIZE; ++i) {
    const double c = 1.0 + (i + 0.5) / AQV_LOG_TABLE_SIZE;
    t.ln_cell[std::size_t(i)] = float(std::log(c));
    t.inv_cell[std::size_t(i)] = float(1.0 / c);
  }
  for (int i = 1; i < AQV_LN_PIXEL_TABLE_SIZE; ++i) {
    t.ln_pixel[std::size_t(i)] = float(std::log(double(i)));
    t.ln_alpha_pixel[std::size_t(i)] = float(std::log(double(alpha) * i));
  }
  for (int s = 1; s < AQV_LN_SUM_TABLE_SIZE; ++s) t.ln_sum[std::size_t(s)] = float(std::log(double(s)));
  return t;
}

MsrcrPlan plan_msrcr(const MsrcrParams& params, int width, int height, int in_channels) {
  validate(params);
  if (width < 1 || height < 1)
    throw Error(ErrorKind::invalid_argument,
                "MSRCR needs an image of at least 1x1 pixels, got " + std::to_string(width) + "x" + std::to_string(height));
  if (in_channels != 1 && in_channels != 3)
    throw Error(ErrorKind::invalid_argument,
                "MSRCR takes 1 (grey) or 3 (B,G,R) channels, got " + std::to_string(in_channels));
  if (std::size_t(width) * std::size_t(height) > (std::size_t(1) << 31))
    throw Error(ErrorKind::invalid_argument, "MSRCR image too large: more than 2^31 pixels");
  MsrcrPlan plan;
  plan.params = params;
  plan.width = width;
  plan.height = height;
  plan.in_channels = in_channels;
  plan.out_channels = (params.gray || in_channels == 1) ? 1 : 3;
  for (float s : params.sigmas) {
    const double sigma = params.sigma_reference_width > 0 ? double(s) * width / params.sigma_reference_width : double(s);
    plan.sigmas.push_back(float(sigma));
    plan.passes.push_back(box_passes_for_sigma(sigma, params.box_passes));
  }
  plan.inv_scales = float(1.0 / double(plan.sigmas.size()));
  const double n = double(width) * double(height);
  plan.rank_lo = std::uint32_t(std::floor(n * params.low_clip_percent / 100.0));
  const double hi = std::ceil(n * (1.0 - params.high_clip_percent / 100.0)) - 1.0;
  plan.rank_hi = std::uint32_t(std::clamp(hi, double(plan.rank_lo), n - 1.0));
  plan.rank_lo = std::min(plan.rank_lo, plan.rank_hi);
  plan.tables = make_msrcr_tables(params.alpha);
  return plan;
}

float msrcr_log(float x, const MsrcrTables& tables) {
  return msrcr_log(x, tables.ln_cell.data(), tables.inv_cell.data());
}

std::array<std::uint32_t, 2> balance_bounds(std::span<const std::uint32_t> histogram, std::uint32_t rank_lo,
                                            std::uint32_t rank_hi) {
  // lo = the bin holding the pixel of rank rank_lo in ascending order; hi likewise for rank_hi.
  std::array<std::uint32_t, 2> bounds{0, 0};
  std::uint64_t cumulative = 0;
  bool have_lo = false;
  for (std::uint32_t b = 0; b < histogram.size(); ++b) {
    cumulative += histogram[b];
    if (!have_lo && cumulative > rank_lo) { bounds[0] = b; have_lo = true; }
    if (cumulative > rank_hi) { bounds[1] = b; break; }
  }
  return bounds;
}

void msrcr(const MsrcrPlan& plan, ConstImageView input, ImageView output, MsrcrIntermediates* out_intermediates) {
  check_view(input, "MSRCR input");
  check_view(output, "MSRCR output");
  const ImageDesc want_in{plan.width, plan.height, plan.in_channels, PixelFormat::u8};
  const ImageDesc want_out{plan.width, plan.height, plan.out_channels, PixelFormat::u8};
  if (!(input.desc == want_in))
    throw Error(ErrorKind::invalid_argument, "MSRCR input is " + to_string(input.desc) + ", plan expects " + to_string(want_in));
  if (!(output.desc == want_out))
    throw Error(ErrorKind::invalid_argument, "MSRCR output is " + to_string(output.desc) + ", plan expects " + to_string(want_out));

  const int w = plan.width, h = plan.height, C = plan.out_channels, S = plan.scales();
  const std::size_t n = std::size_t(w) * std::size_t(h);
  MsrcrIntermediates local;
  MsrcrIntermediates& im = out_intermediates ? *out_intermediates : local;

  // I = pixel + 1 per channel (the grey path converts B,G,R first).
  im.intensity.assign(std::size_t(C) * n, 0.0f);
  std::vector<std::uint16_t> level(std::size_t(C) * n);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* row = input.row(y);
    for (int x = 0; x < w; ++x) {
      const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
      for (int c = 0; c < C; ++c) {
        std::uint8_t p;
        if (C == 1 && plan.in_channels == 3) p = gray_of_bgr(row[3 * x], row[3 * x + 1], row[3 * x + 2]);
        else p = row[plan.in_channels * x + c];
        level[std::size_t(c) * n + i] = std::uint16_t(p + 1);
        im.intensity[std::size_t(c) * n + i] = float(p + 1);
      }
    }
  }

  im.blurred.assign(std::size_t(C * S) * n, 0.0f);
  for (int c = 0; c < C; ++c)
    for (int s = 0; s < S; ++s) {
      std::span<float> plane(im.blurred.data() + std::size_t(c * S + s) * n, n);
      std::copy_n(im.intensity.begin() + std::ptrdiff_t(std::size_t(c) * n), n, plane.begin());
      box_blur(plane, w, h, plan.passes[std::size_t(s)]);
    }

  const MsrcrTables& t = plan.tables;
  im.retinex.assign(std::size_t(C) * n, 0.0f);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t sum_levels = 0;
    for (int c = 0; c < C; ++c) sum_levels += level[std::size_t(c) * n + i];
    for (int c = 0; c < C; ++c) {
      const std::uint32_t l = level[std::size_t(c) * n + i];
      float msr = 0.0f;
      for (int s = 0; s < S; ++s) {
        const float b = std::max(im.blurred[std::size_t(c * S + s) * n + i], 1.0f);
        msr = msr + (t.ln_pixel[l] - msrcr_log(b, t));
      }
      msr = msr * plan.inv_scales;
      const float v = C == 3 ? (t.ln_alpha_pixel[l] - t.ln_sum[sum_levels]) * msr : msr;
      im.retinex[std::size_t(c) * n + i] = v;
    }
  }

  im.bounds.clear();
  const bool balance = plan.params.output == MsrcrOutput::balance;
  std::vector<std::uint32_t> histogram(AQV_MSRCR_HIST_BINS);
  for (int c = 0; c < C; ++c) {
    const float* v = im.retinex.data() + std::size_t(c) * n;
    std::array<std::uint32_t, 2> bounds{0, 0};
    if (balance) {
      std::fill(histogram.begin(), histogram.end(), 0u);
      for (std::size_t i = 0; i < n; ++i) ++histogram[balance_bin(v[i])];
      bounds = balance_bounds(histogram, plan.rank_lo, plan.rank_hi);
      im.bounds.insert(im.bounds.end(), bounds.begin(), bounds.end());
    }
    for (int y = 0; y < h; ++y) {
      std::uint8_t* row = output.row(y);
      for (int x = 0; x < w; ++x) {
        const float value = v[std::size_t(y) * std::size_t(w) + std::size_t(x)];
        row[C * x + c] = balance ? balance_level(balance_bin(value), bounds[0], bounds[1])
                                 : gain_offset_level(value, plan.params.gain, plan.params.offset);
      }
    }
  }
}

HostImage msrcr(const MsrcrParams& params, ConstImageView input) {
  check_view(input, "MSRCR input");
  const MsrcrPlan plan = plan_msrcr(params, input.desc.width, input.desc.height, input.desc.channels);
  HostImage out(ImageDesc{plan.width, plan.height, plan.out_channels, PixelFormat::u8});
  msrcr(plan, input, out.view());
  return out;
}

}  // namespace aquavis::reference
