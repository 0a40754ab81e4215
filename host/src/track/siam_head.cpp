#include "siam_head.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "aquavis/error.hpp"

namespace aquavis::siam {

namespace {

double dot(const float* a, const float* b, std::size_t n) {
  double s = 0;
  for (std::size_t i = 0; i < n; ++i) s += double(a[i]) * double(b[i]);
  return s;
}

double change(double r) { return std::max(r, 1.0 / r); }

// Hanning over `n` points as numpy's, outer product: 1 at the centre of an odd n, 0 at the corners.
std::vector<double> cosine_window(int n) {
  std::vector<double> h(static_cast<std::size_t>(n), 1.0);
  if (n > 1)
    for (int i = 0; i < n; ++i) h[std::size_t(i)] = 0.5 - 0.5 * std::cos(2 * M_PI * i / (n - 1));
  std::vector<double> w(std::size_t(n) * std::size_t(n));
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) w[std::size_t(y * n + x)] = h[std::size_t(y)] * h[std::size_t(x)];
  return w;
}

}  // namespace

double context_side(double w, double h, double context) {
  const double p = context * (w + h);
  return std::sqrt((w + p) * (h + p));
}

std::vector<Box> anchor_shapes(const Box& size, const std::vector<double>& ratios) {
  std::vector<Box> shapes;
  const double area = size.w * size.h;
  for (double r : ratios) shapes.push_back({0, 0, std::sqrt(area * r), std::sqrt(area / r)});
  return shapes;
}

std::vector<float> box_mask(double w, double h, int cells) {
  auto overlap = [&](int i, double extent) {  // of cell [i, i + 1) with the centred [c - e/2, c + e/2)
    const double lo = (cells - extent) / 2, hi = (cells + extent) / 2;
    return std::max(0.0, std::min(hi, i + 1.0) - std::max(lo, double(i)));
  };
  std::vector<float> m(std::size_t(cells) * std::size_t(cells));
  for (int y = 0; y < cells; ++y)
    for (int x = 0; x < cells; ++x) m[std::size_t(y * cells + x)] = float(overlap(x, w) * overlap(y, h));
  return m;
}

AnchorKernels make_kernels(const std::vector<float>& raw_templates, const std::vector<float>& raw_backgrounds,
                           const std::vector<float>& masks, int anchors, int channels, int cells) {
  const std::size_t plane = std::size_t(cells) * std::size_t(cells), map = plane * std::size_t(channels);
  if (raw_templates.size() != map * std::size_t(anchors) || raw_backgrounds.size() != raw_templates.size() ||
      masks.size() != plane * std::size_t(anchors))
    throw Error(ErrorKind::invalid_argument, "siam kernels: template, background or mask maps of the wrong size");
  std::vector<float> templates(raw_templates.size()), backgrounds(raw_backgrounds.size());
  for (std::size_t i = 0; i < templates.size(); ++i) {
    const float m = masks[(i / map) * plane + i % plane];
    templates[i] = raw_templates[i] * m;
    backgrounds[i] = raw_backgrounds[i] * m;
  }
  AnchorKernels k;
  k.anchors = anchors;
  k.channels = channels;
  k.cells = cells;
  k.classification.resize(2 * map * std::size_t(anchors));
  k.regression.resize(4 * map * std::size_t(anchors));
  const double c = (cells - 1) / 2.0;
  for (int a = 0; a < anchors; ++a) {
    const float* T = templates.data() + std::size_t(a) * map;
    const float* B = backgrounds.data() + std::size_t(a) * map;
    std::copy(T, T + map, k.classification.begin() + long(2 * std::size_t(a) * map));
    std::copy(B, B + map, k.classification.begin() + long((2 * std::size_t(a) + 1) * map));
    // rho = <x - B, M (T - B)> / <T - B, M (T - B)> with the unmasked T, B: exactly 1 at x = T, 0 at x = B.
    const float* rawT = raw_templates.data() + std::size_t(a) * map;
    const float* rawB = raw_backgrounds.data() + std::size_t(a) * map;
    double offset = 0, scale = 0;
    for (std::size_t i = 0; i < map; ++i) {
      offset += double(rawB[i]) * (double(T[i]) - double(B[i]));
      scale += (double(rawT[i]) - double(rawB[i])) * (double(T[i]) - double(B[i]));
    }
    k.class_offset.push_back(offset);
    k.class_scale.push_back(std::max(scale, 1e-12));
    // Gradients of the unmasked template (the mask's own edges are not the target's), then masked.
    const float* raw = raw_templates.data() + std::size_t(a) * map;
    const float* M = masks.data() + std::size_t(a) * plane;
    float* G = k.regression.data() + 4 * std::size_t(a) * map;  // dx, dy, sx, sy
    for (int ch = 0; ch < channels; ++ch)
      for (int y = 0; y < cells; ++y)
        for (int x = 0; x < cells; ++x) {
          const std::size_t i = std::size_t(ch) * plane + std::size_t(y * cells + x);
          const float m = M[y * cells + x];
          const float gx = (x > 0 && x + 1 < cells) ? 0.5f * m * (raw[i + 1] - raw[i - 1]) : 0.0f;
          const float gy = (y > 0 && y + 1 < cells) ? 0.5f * m * (raw[i + std::size_t(cells)] - raw[i - std::size_t(cells)]) : 0.0f;
          G[i] = gx;
          G[map + i] = gy;
          G[2 * map + i] = float(x - c) * gx;
          G[3 * map + i] = float(y - c) * gy;
        }
    for (int r = 0; r < 4; ++r) {
      const float* g = G + std::size_t(r) * map;
      k.reg_offset.push_back(dot(raw, g, map));  // <T, G> with the unmasked T, as x = T(u - d) is
      k.reg_scale.push_back(std::max(dot(g, g, map), 1e-12));
    }
  }
  return k;
}

Selection select_proposal(const std::vector<float>& classification, const std::vector<float>& regression,
                          const AnchorKernels& kernels, int response, double stride, const SearchWindow& window, const Box& current,
                          const SiamParams& params) {
  const int k = kernels.anchors, R = response;
  const std::size_t plane = std::size_t(R) * std::size_t(R);
  if (classification.size() != 2 * plane * std::size_t(k) || regression.size() != 4 * plane * std::size_t(k))
    throw Error(ErrorKind::invalid_argument, "siam head: responses of the wrong size");
  static thread_local std::vector<double> hann;
  if (hann.size() != plane) hann = cosine_window(R);
  const std::vector<Box> shapes = anchor_shapes(current, params.anchor_ratios);
  const double side = context_side(current.w, current.h, params.context), ratio = current.w / current.h;
  const double cell_px = stride * window.step;  // frame px between neighbouring response locations

  std::vector<Proposal> all;
  all.reserve(plane * std::size_t(k));
  for (int a = 0; a < k; ++a) {
    const float* fg = classification.data() + 2 * std::size_t(a) * plane;
    const float* bg = fg + plane;
    const float* reg = regression.data() + 4 * std::size_t(a) * plane;
    const double* off = kernels.reg_offset.data() + 4 * a;
    const double* scl = kernels.reg_scale.data() + 4 * a;
    for (int y = 0; y < R; ++y)
      for (int x = 0; x < R; ++x) {
        const std::size_t i = std::size_t(y * R + x);
        Proposal p;
        p.anchor = a;
        p.score = (double(fg[i]) - double(bg[i]) - kernels.class_offset[std::size_t(a)]) / kernels.class_scale[std::size_t(a)];
        auto step = [&](int r, double limit) { return std::clamp((off[r] - double(reg[std::size_t(r) * plane + i])) / scl[r], -limit, limit); };
        const double dx = step(0, params.max_shift), dy = step(1, params.max_shift);
        const double sx = step(2, params.max_scale_step), sy = step(3, params.max_scale_step);
        const double cx = window.cx + (x - (R - 1) / 2.0 + dx) * cell_px;
        const double cy = window.cy + (y - (R - 1) / 2.0 + dy) * cell_px;
        const double w = shapes[std::size_t(a)].w * (1 + sx), h = shapes[std::size_t(a)].h * (1 + sy);
        p.box = {cx - w / 2, cy - h / 2, w, h};
        const double size_change = change(context_side(w, h, params.context) / side);
        const double ratio_change = change(ratio / (w / h));
        p.penalty = std::exp(-(size_change * ratio_change - 1) * params.penalty_k);
        p.penalised = std::max(p.score, 0.0) * p.penalty * (1 - params.window_influence) + hann[i] * params.window_influence;
        all.push_back(p);
      }
  }
  const std::size_t n = std::min(all.size(), std::size_t(std::max(1, params.nms_candidates)));
  std::partial_sort(all.begin(), all.begin() + long(n), all.end(),
                    [](const Proposal& a, const Proposal& b) { return a.penalised > b.penalised; });
  Selection s;
  s.best = all[0];
  std::vector<const Proposal*> kept{&all[0]};
  for (std::size_t i = 1; i < n; ++i) {
    bool overlaps = false;
    for (const Proposal* q : kept) overlaps = overlaps || iou(all[i].box, q->box) > params.nms_iou;
    if (overlaps) continue;
    kept.push_back(&all[i]);
    s.distractor = std::max(s.distractor, all[i].score);
  }
  s.kept = int(kept.size());
  return s;
}

}  // namespace aquavis::siam
