#include "aquavis/reference/fct.hpp"

#include <cmath>
#include <random>
#include <string>
#include <tuple>

#include "aquavis/error.hpp"

namespace aquavis::reference::fct {

FeatureBank make_features(int box_w, int box_h, const FctParams& params) {
  validate(params);
  if (box_w < 1 || box_h < 1)
    throw Error(ErrorKind::invalid_argument, "FCT: the target box must be at least 1x1, got " + std::to_string(box_w) + "x" +
                                                 std::to_string(box_h));
  FeatureBank bank;
  bank.box_w = box_w;
  bank.box_h = box_h;
  bank.count = params.features;
  bank.words.assign(std::size_t(params.features) * AQV_FCT_FEATURE_WORDS, 0);
  // Plain modulo of mt19937's output (which the standard fixes), not std::uniform_int_distribution
  // (whose algorithm is left to the library): the same features on every platform.
  std::mt19937 rng(params.seed);
  auto below = [&](int n) { return int(rng() % std::uint32_t(n)); };
  for (int i = 0; i < params.features; ++i) {
    std::int32_t* f = bank.words.data() + std::size_t(i) * AQV_FCT_FEATURE_WORDS;
    const int rects = params.min_rects + below(params.max_rects - params.min_rects + 1);
    f[0] = rects;
    for (int r = 0; r < rects; ++r) {
      std::int32_t* rect = f + 1 + 5 * r;
      rect[0] = below(box_w);                 // x
      rect[1] = below(box_h);                 // y
      rect[2] = 1 + below(box_w - rect[0]);   // w: inside the box
      rect[3] = 1 + below(box_h - rect[1]);   // h
      rect[4] = (rng() & 1u) ? 1 : -1;        // weight
    }
  }
  return bank;
}

std::vector<Offset> offsets_in_ring(int inner, int outer, int step) {
  std::vector<Offset> out;
  const int reach = (outer - 1) / step * step;
  for (int dy = -reach; dy <= reach; dy += step)
    for (int dx = -reach; dx <= reach; dx += step) {
      const int d2 = dx * dx + dy * dy;
      if (d2 >= inner * inner && d2 < outer * outer) out.push_back({dx, dy});
    }
  return out;
}

std::vector<std::uint32_t> integral_image(ConstImageView frame) {
  check_view(frame, "FCT frame");
  if (frame.desc.format != PixelFormat::u8 || (frame.desc.channels != 1 && frame.desc.channels != 3))
    throw Error(ErrorKind::invalid_argument, "FCT frames must be 8-bit grey or B,G,R, got " + to_string(frame.desc));
  const int w = frame.desc.width, h = frame.desc.height, c = frame.desc.channels;
  const std::size_t stride = std::size_t(w) + 1;
  std::vector<std::uint32_t> ii(stride * (std::size_t(h) + 1), 0);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* row = frame.row(y);
    std::uint32_t line = 0;
    for (int x = 0; x < w; ++x) {
      const std::uint8_t* p = row + x * c;
      const std::uint32_t grey = c == 1 ? p[0] : (29u * p[0] + 150u * p[1] + 77u * p[2] + 128u) >> 8;
      line += grey;
      ii[(std::size_t(y) + 1) * stride + std::size_t(x) + 1] = ii[std::size_t(y) * stride + std::size_t(x) + 1] + line;
    }
  }
  return ii;
}

std::int32_t feature_value(const std::uint32_t* ii, int ii_stride, const std::int32_t* feature, Position p) {
  std::int32_t value = 0;
  const std::size_t s = std::size_t(ii_stride);
  for (int r = 0; r < feature[0]; ++r) {
    const std::int32_t* rect = feature + 1 + 5 * r;
    const std::size_t x0 = std::size_t(p.x + rect[0]), y0 = std::size_t(p.y + rect[1]);
    const std::size_t x1 = x0 + std::size_t(rect[2]), y1 = y0 + std::size_t(rect[3]);
    // Modulo 2^32 the four corners give the exact sum (at most 255 * w * h < 2^32).
    const std::uint32_t sum = ii[y1 * s + x1] - ii[y0 * s + x1] - ii[y1 * s + x0] + ii[y0 * s + x0];
    value += rect[4] * std::int32_t(sum);
  }
  return value;
}

namespace {

void statistics(const std::vector<std::int32_t>& values, int features, std::vector<double>& mu, std::vector<double>& sigma) {
  const std::size_t m = std::size_t(features), n = values.size() / m;
  mu.assign(m, 0.0);
  sigma.assign(m, 0.0);
  if (n == 0) return;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t f = 0; f < m; ++f) mu[f] += values[i * m + f];
  for (auto& v : mu) v /= double(n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t f = 0; f < m; ++f) {
      const double d = values[i * m + f] - mu[f];
      sigma[f] += d * d;
    }
  for (auto& v : sigma) v = std::sqrt(v / double(n));
}

void blend(std::vector<double>& mu, std::vector<double>& sigma, const std::vector<double>& mu_new,
           const std::vector<double>& sigma_new, double l) {
  for (std::size_t f = 0; f < mu.size(); ++f) {
    const double d = mu[f] - mu_new[f];
    sigma[f] = std::sqrt(l * sigma[f] * sigma[f] + (1 - l) * sigma_new[f] * sigma_new[f] + l * (1 - l) * d * d);
    mu[f] = l * mu[f] + (1 - l) * mu_new[f];
  }
}

}  // namespace

void Classifier::update(const std::vector<std::int32_t>& positives, const std::vector<std::int32_t>& negatives, int features,
                        double learning_rate) {
  if (positives.empty() || negatives.empty()) return;  // nothing to learn from (all samples outside the frame)
  std::vector<double> mp, sp, mn, sn;
  statistics(positives, features, mp, sp);
  statistics(negatives, features, mn, sn);
  if (!trained) {
    mu_pos = mp, sigma_pos = sp, mu_neg = mn, sigma_neg = sn;
    trained = true;
    return;
  }
  blend(mu_pos, sigma_pos, mp, sp, learning_rate);
  blend(mu_neg, sigma_neg, mn, sn, learning_rate);
}

ScoreTerms Classifier::terms(double min_sigma) const {
  ScoreTerms t;
  t.words.resize(mu_pos.size() * AQV_FCT_TERM_WORDS);
  double offset = 0;
  for (std::size_t f = 0; f < mu_pos.size(); ++f) {
    const double sp = std::max(sigma_pos[f], min_sigma), sn = std::max(sigma_neg[f], min_sigma);
    float* w = t.words.data() + f * AQV_FCT_TERM_WORDS;
    w[0] = float(mu_pos[f]);
    w[1] = float(1.0 / (2.0 * sp * sp));
    w[2] = float(mu_neg[f]);
    w[3] = float(1.0 / (2.0 * sn * sn));
    offset += std::log(sn / sp);
  }
  t.offset = float(offset);
  return t;
}

float score(const ScoreTerms& terms, const std::int32_t* values, int features) {
  float h = 0.0f;
  for (int f = 0; f < features; ++f) {
    const float* w = terms.words.data() + std::size_t(f) * AQV_FCT_TERM_WORDS;
    const float v = float(values[f]);
    const float dp = v - w[0], dn = v - w[2];
    h = h + (w[3] * (dn * dn) - w[1] * (dp * dp));
  }
  return h + terms.offset;
}

FrameSetup make_frame_setup(int frame_width, int frame_height, int box_w, int box_h, const FctParams& params) {
  if (box_w > frame_width || box_h > frame_height)
    throw Error(ErrorKind::invalid_argument, "FCT: a " + std::to_string(box_w) + "x" + std::to_string(box_h) +
                                                 " box does not fit a " + std::to_string(frame_width) + "x" +
                                                 std::to_string(frame_height) + " frame");
  // A feature sums up to AQV_FCT_MAX_RECTS rectangles of up to 255 * w * h: it must stay an int32.
  if (std::int64_t(box_w) * box_h * 255 * AQV_FCT_MAX_RECTS >= (std::int64_t(1) << 31))
    throw Error(ErrorKind::invalid_argument, "FCT: a " + std::to_string(box_w) + "x" + std::to_string(box_h) +
                                                 " target is too large (at most about 2 million pixels)");
  FrameSetup s;
  s.frame_width = frame_width;
  s.frame_height = frame_height;
  s.bank = make_features(box_w, box_h, params);
  s.coarse = offsets_in_ring(0, params.coarse_radius, params.coarse_step);
  s.fine = offsets_in_ring(0, params.fine_radius, params.fine_step);
  s.positives = offsets_in_ring(0, params.positive_radius, 1);
  return s;
}

namespace {

// Scores of base + each offset; returns the best position (the first maximum) and its score.
std::pair<Position, float> best_of(const FrameSetup& s, const std::vector<std::uint32_t>& ii, const ScoreTerms& terms,
                                   Position base, const std::vector<Offset>& offsets, std::vector<float>& scores) {
  const int m = s.bank.count;
  std::vector<std::int32_t> values(static_cast<std::size_t>(m));
  scores.assign(offsets.size(), AQV_FCT_INVALID_SCORE);
  Position best = base;
  float best_score = AQV_FCT_INVALID_SCORE;
  bool any = false;
  for (std::size_t o = 0; o < offsets.size(); ++o) {
    const Position p{base.x + offsets[o].dx, base.y + offsets[o].dy};
    if (!fits(p, s.bank.box_w, s.bank.box_h, s.frame_width, s.frame_height)) continue;
    for (int f = 0; f < m; ++f) values[std::size_t(f)] = feature_value(ii.data(), s.frame_width + 1, s.bank.feature(f), p);
    scores[o] = score(terms, values.data(), m);
    if (!any || scores[o] > best_score) best = p, best_score = scores[o], any = true;
  }
  return {best, best_score};
}

void training_features(const FrameSetup& s, const std::vector<std::uint32_t>& ii, Position at, const std::vector<Offset>& offsets,
                       std::vector<std::int32_t>& values, std::vector<std::uint8_t>& valid) {
  const std::size_t m = std::size_t(s.bank.count);
  values.assign(offsets.size() * m, 0);
  valid.assign(offsets.size(), 0);
  for (std::size_t o = 0; o < offsets.size(); ++o) {
    const Position p{at.x + offsets[o].dx, at.y + offsets[o].dy};
    if (!fits(p, s.bank.box_w, s.bank.box_h, s.frame_width, s.frame_height)) continue;
    valid[o] = 1;
    for (std::size_t f = 0; f < m; ++f) values[o * m + f] = feature_value(ii.data(), s.frame_width + 1, s.bank.feature(int(f)), p);
  }
}

}  // namespace

FrameResult run_frame(const FrameSetup& s, const std::vector<std::uint32_t>& ii, const ScoreTerms& terms, const FrameInput& in) {
  if (!fits(in.start, s.bank.box_w, s.bank.box_h, s.frame_width, s.frame_height))
    throw Error(ErrorKind::invalid_argument, "FCT: the start position must keep the box inside the frame");
  if (in.search && terms.words.size() != std::size_t(s.bank.count) * AQV_FCT_TERM_WORDS)
    throw Error(ErrorKind::invalid_argument, "FCT: a search needs the classifier terms of all " + std::to_string(s.bank.count) + " features");
  FrameResult r;
  r.coarse_best = r.best = in.start;
  if (in.search) {
    std::tie(r.coarse_best, r.coarse_score) = best_of(s, ii, terms, in.start, s.coarse, r.coarse_scores);
    std::tie(r.best, r.score) = best_of(s, ii, terms, r.coarse_best, s.fine, r.fine_scores);
  }
  training_features(s, ii, r.best, s.positives, r.positive_features, r.positive_valid);
  training_features(s, ii, r.best, in.negatives, r.negative_features, r.negative_valid);
  return r;
}

}  // namespace aquavis::reference::fct
