// The block kernels of the CPU background models (cpu_background.cpp), included once per build inside
// that build's namespace and `#pragma GCC target` region: GCC types a vector comparison by the target of
// the function it is written in, so always-inlined templates written outside the region compile their
// 512-bit comparisons for SSE2 and scalarise them (GCC 12). Before the include: AQV_BG_ISA (512: AVX-512
// F/VL/DQ/BW, 2: AVX2, 0: baseline), kLanes (pixels per block) and the types of cpu_background.cpp.
//
// A block is kLanes adjacent pixels of the flat index; its state is the reference's planes for those
// pixels with plane stride kLanes: plane p (weights 0..K-1, variances K..2K-1, means 2K + j*C + c) is
// one vector at st + p * kLanes, so a block's K*(2+C) vectors are contiguous (one memory stream).

constexpr int L = kLanes;
typedef float vf __attribute__((vector_size(L * sizeof(float))));
typedef std::int32_t vi __attribute__((vector_size(L * sizeof(std::int32_t))));
typedef std::uint8_t vb __attribute__((vector_size(L)));

AQV_INLINE vf load(const float* p) {
  vf v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
AQV_INLINE void store(float* p, const vf& v) { std::memcpy(p, &v, sizeof v); }

// Whether any lane of a -1/0 mask is set.
AQV_INLINE bool any_lane(const vi& m) {
#if AQV_BG_ISA == 512
  return _mm512_test_epi32_mask(__m512i(m), __m512i(m)) != 0;
#elif AQV_BG_ISA == 2
  return !_mm256_testz_si256(__m256i(m), __m256i(m));
#elif defined(__SSE2__)
  return _mm_movemask_epi8(__m128i(m)) != 0;
#else
  std::uint64_t part[sizeof(vi) / 8];
  std::memcpy(part, &m, sizeof m);
  std::uint64_t r = 0;
  for (std::size_t q = 0; q < sizeof(vi) / 8; ++q) r |= part[q];
  return r != 0;
#endif
}

// Whether every lane of a -1/0 mask is set.
AQV_INLINE bool all_lanes(const vi& m) {
#if AQV_BG_ISA == 512
  return _mm512_test_epi32_mask(__m512i(m), __m512i(m)) == 0xFFFF;
#elif AQV_BG_ISA == 2
  return _mm256_movemask_ps(__m256(m)) == 0xFF;
#elif defined(__SSE2__)
  return _mm_movemask_epi8(__m128i(m)) == 0xFFFF;
#else
  return !any_lane(~m);
#endif
}

// L bytes as L int32 lanes (GCC 12 scalarises __builtin_convertvector from 8 to 32 bits). The maskz
// form with all lanes set is the same instruction; the plain one warns (maybe-uninitialized) in GCC 12.
AQV_INLINE vi widen(const std::uint8_t* p) {
#if AQV_BG_ISA == 512
  return vi(_mm512_maskz_cvtepu8_epi32(__mmask16(0xFFFF), _mm_loadu_si128(reinterpret_cast<const __m128i*>(p))));
#elif AQV_BG_ISA == 2
  return vi(_mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p))));
#elif defined(__SSE2__)
  static_assert(L == 4);
  std::int32_t word;
  std::memcpy(&word, p, sizeof word);
  const __m128i zero = _mm_setzero_si128();
  return vi(_mm_unpacklo_epi16(_mm_unpacklo_epi8(_mm_cvtsi32_si128(word), zero), zero));
#else
  vi r;
  for (int l = 0; l < L; ++l) r[l] = p[l];
  return r;
#endif
}

// Channel c of three interleaved-channel vectors: element 3l + c of f0 | f1 | f2, by two two-source
// shuffles (AVX-512: vpermt2ps).
template <int c, int... l>
AQV_INLINE vf channel(const vf& f0, const vf& f1, const vf& f2, std::integer_sequence<int, l...>) {
  const vf a = __builtin_shufflevector(f0, f1, (3 * l + c < 2 * L ? 3 * l + c : 0)...);
  return __builtin_shufflevector(a, f2, (3 * l + c < 2 * L ? l : L + 3 * l + c - 2 * L)...);
}

// A block's L*C interleaved samples as C vectors (channel c of lane l = src[l*C + c]): the 3L bytes as
// three vectors of L floats, then the channels picked out of them.
template <int C>
AQV_INLINE void load_samples(const std::uint8_t* src, vf (&x)[C]) {
  if constexpr (C == 1) {
    x[0] = __builtin_convertvector(widen(src), vf);
  } else {
    static_assert(C == 3);
    const vf f0 = __builtin_convertvector(widen(src), vf), f1 = __builtin_convertvector(widen(src + L), vf),
             f2 = __builtin_convertvector(widen(src + 2 * L), vf);
    constexpr std::make_integer_sequence<int, L> lanes{};
    x[0] = channel<0>(f0, f1, f2, lanes);
    x[1] = channel<1>(f0, f1, f2, lanes);
    x[2] = channel<2>(f0, f1, f2, lanes);
  }
}

// A -1/0 mask as L mask bytes (0 or 255; GCC 12 scalarises __builtin_convertvector to bytes but for 512 bits).
// Lanes of 1..127 (the shadow label) store as that byte too: the packs saturate to -128..127, 512 bits truncate.
AQV_INLINE void store_mask(const vi& m, std::uint8_t* dst) {
#if AQV_BG_ISA == 2
  const __m256i v = __m256i(m);
  const __m128i h = _mm_packs_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  _mm_storel_epi64(reinterpret_cast<__m128i*>(dst), _mm_packs_epi16(h, h));
#elif AQV_BG_ISA == 0 && defined(__SSE2__)
  const __m128i h = _mm_packs_epi32(__m128i(m), __m128i(m));
  const std::int32_t word = _mm_cvtsi128_si32(_mm_packs_epi16(h, h));
  std::memcpy(dst, &word, sizeof word);
#else
  const vb b = __builtin_convertvector(m, vb);
  std::memcpy(dst, &b, sizeof b);
#endif
}

// GMM constants of a frame, as lanes; the shadow ones set only in the shadow specialisation.
struct GmmLanes {
  float alpha, match2, ratio, var_min;
  vf zero, one, var_min_v, var0_v, weight0_v;
  float shadow_tau;
  vi shadow_label_v;
};

AQV_INLINE vf splat(float v) { return vf{} + v; }

// One block's model in registers: its components in sorted order.
template <int K, int C>
struct GmmBlock {
  vf w[K], var[K], mu[K][C];
};

// GMM on one block: the per-lane form of reference::gmm_pixel (background.cl, AQV_BG_METHOD_GMM). Every
// branch of the reference is a per-lane select between values the reference computes, each by the
// reference's expression in its order (add, sub, mul, compare only; -ffp-contract=off keeps them
// unfused). hit[j]: -1 in the lanes whose component j matched (after learning: or replaced the last one;
// after the sort: component j in sorted order); no lane set in any: no match and no learning.

// 1. The first used component, in sorted order, within d^2 var; returns the lanes that found one.
template <int K, int C>
AQV_INLINE vi gmm_match(const GmmLanes& g, const GmmBlock<K, C>& m, const vf (&x)[C], vf (&d2)[K], vi (&hit)[K]) {
  vi found = {};
  AQV_UNROLL
  for (int j = 0; j < K; ++j) {
    d2[j] = g.zero;
    AQV_UNROLL
    for (int c = 0; c < C; ++c) {
      const vf diff = x[c] - m.mu[j][c];
      d2[j] = d2[j] + diff * diff;
    }
    hit[j] = (m.w[j] > 0.0f) & (d2[j] < g.match2 * m.var[j]) & ~found;
    found = found | hit[j];
  }
  return found;
}

// 2. Learning, up to the sort. The hit's variance, d^2 (its sum of squared differences: the means have not
// changed since step 1) and means are picked once, updated once and put back in its slot.
template <int K, int C>
AQV_INLINE void gmm_learn(const GmmLanes& g, GmmBlock<K, C>& m, const vf (&x)[C], const vf (&d2)[K], vi (&hit)[K],
                          const vi& found) {
  const float alpha = g.alpha;
  const vf zero = g.zero;
  vf(&w)[K] = m.w;
  vf(&var)[K] = m.var;
  vf(&mu)[K][C] = m.mu;
  vf hv = var[0], hd = d2[0], hm[C];
  AQV_UNROLL
  for (int c = 0; c < C; ++c) hm[c] = mu[0][c];
  AQV_UNROLL
  for (int j = 1; j < K; ++j) {
    hv = hit[j] ? var[j] : hv;
    hd = hit[j] ? d2[j] : hd;
    AQV_UNROLL
    for (int c = 0; c < C; ++c) hm[c] = hit[j] ? mu[j][c] : hm[c];
  }
  vf v = hv + alpha * (hd - hv);
  v = v > g.var_min ? v : g.var_min_v;
  vf u[C];
  AQV_UNROLL
  for (int c = 0; c < C; ++c) {
    u[c] = hm[c] + alpha * (x[c] - hm[c]);
    u[c] = u[c] < AQV_BG_MIN_MEAN ? zero : u[c];
  }
  AQV_UNROLL
  for (int j = 0; j < K; ++j) {
    // Used weights: w + alpha (1 - w) for the hit, w - alpha w = w + alpha (0 - w) for the others (the
    // same bits: alpha (-w) = -(alpha w) and w + (-y) = w - y are exact in IEEE arithmetic).
    const vf t = (hit[j] ? g.one : zero) - w[j];
    vf nw = w[j] + alpha * t;
    nw = nw < AQV_GMM_MIN_WEIGHT ? zero : nw;
    w[j] = w[j] > 0.0f ? nw : w[j];
    var[j] = hit[j] ? v : var[j];
    AQV_UNROLL
    for (int c = 0; c < C; ++c) mu[j][c] = hit[j] ? u[c] : mu[j][c];
  }
  // No hit: the last component is replaced.
  const vi miss = ~found;
  w[K - 1] = miss ? g.weight0_v : w[K - 1];
  var[K - 1] = miss ? g.var0_v : var[K - 1];
  AQV_UNROLL
  for (int c = 0; c < C; ++c) mu[K - 1][c] = miss ? x[c] : mu[K - 1][c];
  hit[K - 1] = hit[K - 1] | miss;
}

// Whether the stable insertion sort by fitness (descending) moves anything: it moves nothing in a lane
// where no component is fitter than the one before it (each j's first comparison fails and breaks).
template <int K, int C>
AQV_INLINE bool gmm_unsorted(const GmmBlock<K, C>& m) {
  vi unsorted = {};
  AQV_UNROLL
  for (int q = 1; q < K; ++q)
    unsorted = unsorted | (m.w[q] * m.w[q] * m.var[q - 1] > m.w[q - 1] * m.w[q - 1] * m.var[q]);
  return any_lane(unsorted);
}

// The insertion sort; a lane whose comparison fails stops moving for the rest of this j (the reference's
// break). The hit masks move with their components.
template <int K, int C>
AQV_INLINE void gmm_sort(GmmBlock<K, C>& m, vi (&hit)[K]) {
  vf(&w)[K] = m.w;
  vf(&var)[K] = m.var;
  vf(&mu)[K][C] = m.mu;
  AQV_UNROLL
  for (int j = 1; j < K; ++j) {
    vi moving = ~vi{};
    AQV_UNROLL
    for (int q = j; q > 0; --q) {
      const vf a = w[q] * w[q] * var[q - 1], b = w[q - 1] * w[q - 1] * var[q];
      moving = moving & (a > b);
      const vf tw = w[q], tv = var[q];
      w[q] = moving ? w[q - 1] : w[q];
      w[q - 1] = moving ? tw : w[q - 1];
      var[q] = moving ? var[q - 1] : var[q];
      var[q - 1] = moving ? tv : var[q - 1];
      AQV_UNROLL
      for (int c = 0; c < C; ++c) {
        const vf tm = mu[q][c];
        mu[q][c] = moving ? mu[q - 1][c] : mu[q][c];
        mu[q - 1][c] = moving ? tm : mu[q - 1][c];
      }
      const vi th = hit[q];
      hit[q] = moving ? hit[q - 1] : hit[q];
      hit[q - 1] = moving ? th : hit[q - 1];
    }
  }
}

// GMM step 3: background iff the weights sorted before the pixel's component are <= T * (all weights).
template <int K, int C>
AQV_INLINE vi gmm_foreground(const GmmLanes& g, const GmmBlock<K, C>& m, const vi (&hit)[K]) {
  vf total = g.zero, before = g.zero;
  vi any = {};
  AQV_UNROLL
  for (int j = 0; j < K; ++j) {
    before = hit[j] ? total : before;
    total = total + m.w[j];
    any = any | hit[j];
  }
  return ~any | (before > g.ratio * total);
}

// Shadows (reference::shadow_of / gmm_shadow / gbm_shadow; background.hpp), on the model after the
// block's update, in registers; built only into the shadow specialisations of the blocks. Each value by
// the reference's expression in its order, no division; every lane computes everything (the reference's
// early returns only skip values that do not change its answer).

// The lanes whose pixel is a shadow of the component (mu, var): num = x.mu, den = mu.mu (channel order),
// then den > 0, num <= den, num >= tau den and sum_c (num mu_c - den x_c)^2 < ((d^2 var) num) num.
template <int C>
AQV_INLINE vi shadow_of(float tau, float match2, const vf (&mu)[C], const vf& var, const vf (&x)[C]) {
  vf num = {}, den = {};
  AQV_UNROLL
  for (int c = 0; c < C; ++c) {
    num = num + x[c] * mu[c];
    den = den + mu[c] * mu[c];
  }
  const vi bright = (den > 0.0f) & (num <= den) & (num >= tau * den);
  vf dist = {};
  AQV_UNROLL
  for (int c = 0; c < C; ++c) {
    const vf e = num * mu[c] - den * x[c];
    dist = dist + e * e;
  }
  return bright & (dist < match2 * var * num * num);
}

// GMM (reference::gmm_shadow): the foreground lanes that are a shadow of one of the background
// components j = 0, 1, ... (in sorted order, while the weights sorted before j are <= T * total).
template <int K, int C>
AQV_INLINE vi gmm_shadow(const GmmLanes& g, const GmmBlock<K, C>& m, const vf (&x)[C], const vi& foreground) {
  vf total = g.zero;
  AQV_UNROLL
  for (int j = 0; j < K; ++j) total = total + m.w[j];
  vf before = g.zero;
  vi open = foreground, shadow = {};
  AQV_UNROLL
  for (int j = 0; j < K; ++j) {
    open = open & ~(before > g.ratio * total);  // once past the background components, stays past
    shadow = shadow | (open & shadow_of<C>(g.shadow_tau, g.match2, m.mu[j], m.var[j], x));
    before = before + m.w[j];
  }
  return shadow;
}

// The mask bytes' lanes: 0 background, -1 (255) foreground, the label (0 or 127) a shadow.
AQV_INLINE vi shadow_mask(const vi& foreground, const vi& shadow, const vi& label) { return shadow ? label : foreground; }

// GMM over `blocks` whole blocks: state st (K*(2+C)*L floats a block), samples in, mask bytes out.
// Shadows: the shadow test after the update (off, the blocks are the code they were before shadows).
template <int K, int C, bool Learn, bool Shadows = false>
AQV_INLINE void gmm_blocks(const BackgroundConstants& k, float* st, const std::uint8_t* in, std::uint8_t* out,
                           std::size_t blocks) {
  GmmLanes g;
  g.alpha = k.alpha;
  g.match2 = k.match2;
  g.ratio = k.ratio;
  g.var_min = k.var_min;
  g.zero = vf{};
  g.one = splat(1.0f);
  g.var_min_v = splat(k.var_min);
  g.var0_v = splat(k.var0);
  g.weight0_v = splat(k.weight0);
  if constexpr (Shadows) {
    g.shadow_tau = k.shadow_tau;
    g.shadow_label_v = vi{} + std::int32_t(k.shadow_label);  // 0 or 127 (BackgroundParams check)
  }
  constexpr int P = K * (2 + C);
  // The state 256 pixels ahead (20 KB at K = 4 colour) is prefetched: 640x480 colour, one thread, 1.6 ->
  // 0.8 ms (the hardware prefetcher alone keeps too few lines in flight).
  constexpr std::size_t ahead = 256 / L;
  for (std::size_t b = 0; b < blocks; ++b, st += P * L, in += C * L, out += L) {
    if (b + ahead < blocks) {
      AQV_UNROLL
      for (int q = 0; q < P * L; q += 64 / int(sizeof(float))) __builtin_prefetch(st + ahead * P * L + q);
    }
    GmmBlock<K, C> m;
    AQV_UNROLL
    for (int j = 0; j < K; ++j) {
      m.w[j] = load(st + j * L);
      m.var[j] = load(st + (K + j) * L);
      AQV_UNROLL
      for (int c = 0; c < C; ++c) m.mu[j][c] = load(st + (2 * K + j * C + c) * L);
    }
    vf x[C];
    load_samples<C>(in, x);
    vf d2[K];
    vi hit[K];
    const vi found = gmm_match<K, C>(g, m, x, d2, hit);
    if constexpr (Learn) {
      // Every lane matched its first component (once the model has settled: 94% of the blocks at 640x480
      // colour, 97% grey): the same code with the masks as constants, which GCC folds away, and only the
      // weights and the first component change.
      const bool first = all_lanes(hit[0]);
      if (first) {
        AQV_UNROLL
        for (int j = 0; j < K; ++j) hit[j] = j == 0 ? ~vi{} : vi{};
        gmm_learn<K, C>(g, m, x, d2, hit, ~vi{});
      } else {
        gmm_learn<K, C>(g, m, x, d2, hit, found);
      }
      // 99% of the blocks have no lane to sort once the model has settled.
      const bool sort = gmm_unsorted<K, C>(m);
      if (sort) gmm_sort<K, C>(m, hit);
      // Vectors that did not change are not stored, so that their cache lines stay clean.
      AQV_UNROLL
      for (int j = 0; j < K; ++j) {
        if (j > 0 && first && !sort) break;
        store(st + (K + j) * L, m.var[j]);
        AQV_UNROLL
        for (int c = 0; c < C; ++c) store(st + (2 * K + j * C + c) * L, m.mu[j][c]);
      }
      AQV_UNROLL
      for (int j = 0; j < K; ++j) store(st + j * L, m.w[j]);
    }
    const vi foreground = gmm_foreground<K, C>(g, m, hit);
    if constexpr (Shadows) {
      // On the updated, sorted components (m); a block without foreground has no shadow to test.
      vi bytes = foreground;
      if (any_lane(foreground)) bytes = shadow_mask(foreground, gmm_shadow<K, C>(g, m, x, foreground), g.shadow_label_v);
      store_mask(bytes, out);
    } else {
      store_mask(foreground, out);
    }
  }
}

// GBM over `blocks` whole blocks (background.cl, AQV_BG_METHOD_GBM): planes weight, variance, C means.
// Shadows as in gmm_blocks (reference::gbm_shadow: the one component, updated, is the background).
template <int C, bool Learn, bool Shadows = false>
AQV_INLINE void gbm_blocks(const BackgroundConstants& k, float* st, const std::uint8_t* in, std::uint8_t* out,
                           std::size_t blocks) {
  const float alpha = k.alpha, match2 = k.match2, var_min = k.var_min, slow = k.alpha * k.foreground_factor;
  const vf zero = {}, one = splat(1.0f), alpha_v = splat(alpha), slow_v = splat(slow), var_min_v = splat(var_min),
           var0_v = splat(k.var0);
  [[maybe_unused]] const float shadow_tau = k.shadow_tau;
  [[maybe_unused]] const vi shadow_label_v = vi{} + std::int32_t(k.shadow_label);  // 0 or 127
  constexpr int P = 2 + C;
  for (std::size_t b = 0; b < blocks; ++b, st += P * L, in += C * L, out += L) {
    vf x[C];
    load_samples<C>(in, x);
    vf w = load(st), var = load(st + L), mu[C];
    AQV_UNROLL
    for (int c = 0; c < C; ++c) mu[c] = load(st + (2 + c) * L);
    const vi first = ~(w > 0.0f);  // the first frame this pixel sees is its background
    vf d2 = zero;
    AQV_UNROLL
    for (int c = 0; c < C; ++c) {
      const vf diff = x[c] - mu[c];
      d2 = d2 + diff * diff;
    }
    const vi foreground = ~(d2 < match2 * var) & ~first;
    if constexpr (Learn) {
      const vf rate = foreground ? slow_v : alpha_v;
      AQV_UNROLL
      for (int c = 0; c < C; ++c) {
        vf m = mu[c] + rate * (x[c] - mu[c]);
        m = m < AQV_BG_MIN_MEAN ? zero : m;
        store(st + (2 + c) * L, first ? x[c] : m);
      }
      vf v = var + rate * (d2 - var);
      v = v > var_min ? v : var_min_v;
      store(st, first ? one : w);
      store(st + L, first ? var0_v : v);
    }
    if constexpr (Shadows) {
      vi bytes = foreground;
      if (any_lane(foreground)) {
        if constexpr (Learn) {  // the updated model, just stored (the learning code stays as it is without shadows)
          var = load(st + L);
          AQV_UNROLL
          for (int c = 0; c < C; ++c) mu[c] = load(st + (2 + c) * L);
        }
        bytes = shadow_mask(foreground, foreground & shadow_of<C>(shadow_tau, match2, mu, var, x), shadow_label_v);
      }
      store_mask(bytes, out);
    } else {
      store_mask(foreground, out);
    }
  }
}

// `blocks` whole blocks, specialised on the model; false when no specialisation fits. run_blocks<true>:
// the shadow specialisations, a function of their own, so that the shadows-off blocks keep their code
// (the same instructions as before shadows; a template wrapper always-inlined into two functions did
// not: GCC 12 allocated their registers differently). cpu_background.cpp picks one once a frame.
template <bool Shadows>
bool run_blocks(const BackgroundConstants& k, float* st, const std::uint8_t* in, std::uint8_t* out,
                std::size_t blocks) {
  const bool learn = k.alpha > 0.0f;
#define AQV_BG_CASE(KK, CC)                                                \
  if (k.components == KK && k.channels == CC) {                            \
    if (learn) gmm_blocks<KK, CC, true, Shadows>(k, st, in, out, blocks);  \
    else gmm_blocks<KK, CC, false, Shadows>(k, st, in, out, blocks);       \
    return true;                                                           \
  }
  if (k.method == AQV_BG_METHOD_GMM) {
    AQV_BG_CASE(3, 1) AQV_BG_CASE(4, 1) AQV_BG_CASE(5, 1)
    AQV_BG_CASE(3, 3) AQV_BG_CASE(4, 3) AQV_BG_CASE(5, 3)
    return false;
  }
#undef AQV_BG_CASE
  if (k.components != 1) return false;
  if (k.channels == 1) {
    if (learn) gbm_blocks<1, true, Shadows>(k, st, in, out, blocks);
    else gbm_blocks<1, false, Shadows>(k, st, in, out, blocks);
    return true;
  }
  if (k.channels == 3) {
    if (learn) gbm_blocks<3, true, Shadows>(k, st, in, out, blocks);
    else gbm_blocks<3, false, Shadows>(k, st, in, out, blocks);
    return true;
  }
  return false;
}
