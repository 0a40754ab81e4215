// The background models on the CPU backend: bit for bit reference::gmm_pixel / gbm_pixel
// (reference/include/aquavis/reference/background_pixel.hpp), in the reference's state planes.
//
// Design: the branch-free structure of kernels/opencl/background.cl in GCC vector extensions. A block
// of L adjacent pixels of the flat index i = y*w + x is one vector per plane (lane l = pixel i + l). The
// hit is a -1/0 mask per component that moves with its component through the insertion sort; the sort's
// `break` is a mask that once clear stays clear; every branch of the reference is a per-lane select
// between values the reference computes, each by the reference's expression in its order (add, sub,
// mul, compare only; -ffp-contract=off keeps them unfused). Specialised on K (3..5), C (1, 3) and
// whether the frame learns, so that a block's planes live in registers. Three builds, picked once at
// run time: AVX-512VL with 8 lanes (256-bit vectors, 32 registers), AVX2 with 8 lanes, and the baseline
// (SSE2 / any GCC target) with 4. Pixels that do not fill a block (the image's tail, or each row's tail
// when a view is padded) run the reference's own scalar code. Threads: TBB tasks (cpu_threads.hpp) take
// contiguous ranges of the flat index, a multiple of every block size each (rows when a view is padded).
// Shadows (BackgroundParams::shadows) are a further specialisation of the blocks, in functions of their
// own picked from the frame's constants: the shadow lanes run after a block's update, on its model in
// registers; off, the blocks are the code they were before shadows.
//
// Measurements that chose this (this 2-core AMD EPYC with AVX-512, one thread, K = 4, ms per frame):
//                        640x480 grey   640x480 colour
//   reference per pixel       6.2            9.1
//   SSE2, 4 lanes             2.1            9.4
//   AVX2, 4 lanes             1.5            6.5
//   AVX2, 8 lanes             0.95           4.7
//   AVX-512VL, 8 lanes        0.74           3.5
// 16 lanes in 512-bit vectors: GCC 12 scalarises their comparisons (3x slower than 8 lanes) and ICEs
// (do_store_flag) on the sort's mask chain. `#pragma GCC unroll` on the component loops: 0.95 -> 0.72
// ms (the per-block arrays become registers). The sort's early exit when no lane moves: grey 1.25 ->
// 1.0 ms (measured before the unrolling); colour slower with it, so grey only.
// bench --stages gmm, grey K = 4, 2 threads, medians, one quiet run (x = OpenCV bgsegm MOG / ours):
//   640x480: reference per pixel 2.56 ms (1.20x MOG), this 0.55 ms (5.7x);
//   320x240: 0.68 ms (1.11x) -> 0.15 ms (5.1x). With OMP_NUM_THREADS=1: 0.87 ms (3.8x), 0.20 ms (3.9x).
// On a loaded machine both versions' medians snapped to 8 or 12 ms under OpenMP: the team waited for a
// worker the scheduler parked behind the master; with TBB the caller never waits for an idle worker.
#include "cpu_background.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "aquavis/error.hpp"
#include "cpu_device.hpp"
#include "cpu_threads.hpp"

#if defined(__GNUC__)
#define AQV_INLINE __attribute__((always_inline)) inline
// Loops over components, channels and sort steps unrolled before GCC's scalar replacement, so that the
// per-block arrays are registers, not stack slots (the sort's early break kept them in memory).
#define AQV_UNROLL _Pragma("GCC unroll 16")
#else
#define AQV_INLINE inline
#define AQV_UNROLL
#endif

namespace aquavis::cpu {
namespace {

using reference::BackgroundConstants;

// One contiguous run of pixels [i0, i0 + count) of the flat index: its samples and mask bytes.
struct Span {
  const std::uint8_t* in;  // count * C bytes
  std::uint8_t* out;       // count bytes
  std::size_t i0, count;
};

struct Planes {
  float* weight;
  float* variance;
  float* mean;
  std::size_t n;  // plane stride
};

template <int L>
struct Lanes {
  typedef float vf __attribute__((vector_size(L * sizeof(float))));
  typedef std::int32_t vi __attribute__((vector_size(L * sizeof(std::int32_t))));
};

// Whether any lane of a -1/0 mask is set.
template <class V>
AQV_INLINE bool any_lane(const V& m) {
  std::uint64_t part[sizeof(V) / 8];
  std::memcpy(part, &m, sizeof m);
  std::uint64_t r = 0;
  for (std::size_t q = 0; q < sizeof(V) / 8; ++q) r |= part[q];
  return r != 0;
}

// GMM constants of a frame, as lanes.
template <int L>
struct GmmLanes {
  using vf = typename Lanes<L>::vf;
  float alpha, match2, ratio, var_min;
  vf zero, var_min_v, var0_v, weight0_v;
};

// A block's L*C interleaved 8-bit samples as C vectors of L floats (channel c of lane l = src[l*C + c]).
template <int C, int L>
AQV_INLINE void load_samples(const std::uint8_t* src, typename Lanes<L>::vf (&x)[C]) {
  using vf = typename Lanes<L>::vf;
  using vi = typename Lanes<L>::vi;
  std::int32_t f[C][L];
  AQV_UNROLL
  for (int c = 0; c < C; ++c)
    for (int l = 0; l < L; ++l) f[c][l] = src[l * C + c];
  AQV_UNROLL
  for (int c = 0; c < C; ++c) {
    vi v;
    std::memcpy(&v, f[c], sizeof(vi));
    x[c] = __builtin_convertvector(v, vf);
  }
}

// One block's model: L pixels' components.
template <int K, int C, int L>
struct GmmBlock {
  using vf = typename Lanes<L>::vf;
  vf w[K], var[K], mu[K][C];
};

// GMM, one block of L pixels, in registers: the per-lane form of reference::gmm_pixel (background.cl,
// AQV_BG_METHOD_GMM). src: the block's L*C samples, dst: its L mask bytes.
template <int K, int C, int L, bool Learn>
AQV_INLINE void gmm_update(const GmmLanes<L>& g, GmmBlock<K, C, L>& m, const std::uint8_t* src, std::uint8_t* dst) {
  using vf = typename Lanes<L>::vf;
  using vi = typename Lanes<L>::vi;
  const float alpha = g.alpha, match2 = g.match2, ratio = g.ratio, var_min = g.var_min;
  const vf zero = g.zero;
  vf(&w)[K] = m.w;
  vf(&var)[K] = m.var;
  vf(&mu)[K][C] = m.mu;
  vf x[C];
  load_samples<C, L>(src, x);
  vf d2[K];
  vi hit[K];
  // 1. The first used component, in sorted order, within d^2 var.
  vi found = {};
  AQV_UNROLL
  for (int j = 0; j < K; ++j) {
    d2[j] = zero;
    AQV_UNROLL
    for (int c = 0; c < C; ++c) {
      const vf diff = x[c] - mu[j][c];
      d2[j] = d2[j] + diff * diff;
    }
    hit[j] = (w[j] > 0.0f) & (d2[j] < match2 * var[j]) & ~found;
    found = found | hit[j];
  }
  if constexpr (Learn) {
    // 2. Weights of the used components; the hit learns (d2[j] is its sum of squared differences: the
    // means have not changed since step 1); no hit: the last component is replaced.
    AQV_UNROLL
    for (int j = 0; j < K; ++j) {
      vf nw = hit[j] ? w[j] + alpha * (1.0f - w[j]) : w[j] - alpha * w[j];
      nw = nw < AQV_GMM_MIN_WEIGHT ? zero : nw;
      w[j] = w[j] > 0.0f ? nw : w[j];
      vf v = var[j] + alpha * (d2[j] - var[j]);
      v = v > var_min ? v : g.var_min_v;
      var[j] = hit[j] ? v : var[j];
      AQV_UNROLL
      for (int c = 0; c < C; ++c) {
        vf u = mu[j][c] + alpha * (x[c] - mu[j][c]);
        u = u < AQV_BG_MIN_MEAN ? zero : u;
        mu[j][c] = hit[j] ? u : mu[j][c];
      }
    }
    const vi miss = ~found;
    w[K - 1] = miss ? g.weight0_v : w[K - 1];
    var[K - 1] = miss ? g.var0_v : var[K - 1];
    AQV_UNROLL
    for (int c = 0; c < C; ++c) mu[K - 1][c] = miss ? x[c] : mu[K - 1][c];
    hit[K - 1] = hit[K - 1] | miss;
    // Stable insertion sort by fitness, descending; a lane whose comparison fails stops moving for the
    // rest of this j (the reference's break).
    AQV_UNROLL
    for (int j = 1; j < K; ++j) {
      vi moving = ~vi{};
      AQV_UNROLL
      for (int q = j; q > 0; --q) {
        const vf a = w[q] * w[q] * var[q - 1], b = w[q - 1] * w[q - 1] * var[q];
        moving = moving & (a > b);
        // No lane moves further: the rest of this j is a no-op. Grey only (one thread, 640x480: grey
        // 1.2 -> 0.78 ms; colour 3.6 -> 4.0 ms, its 20 planes' loads suffer from the mispredictions).
        if constexpr (C == 1)
          if (!any_lane(moving)) break;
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
  // 3. Background iff the weights sorted before the pixel's component are <= T * (all weights).
  vf total = zero, before = zero;
  vi any = {};
  AQV_UNROLL
  for (int j = 0; j < K; ++j) {
    before = hit[j] ? total : before;
    total = total + w[j];
    any = any | hit[j];
  }
  const vi foreground = ~any | (before > ratio * total);
  for (int l = 0; l < L; ++l) dst[l] = std::uint8_t(foreground[l]);
}

// Shadows (reference::shadow_of / gmm_shadow / gbm_shadow), on a block's model after its update, in
// registers; only built into the blocks when shadows are on. The update wrote the block's mask bytes;
// the foreground lanes (255) that are shadows become the shadow label. Branch-free over the lanes, each
// value by the reference's expression in its order; a block without foreground returns at once.
struct ShadowConstants {
  float tau, match2, ratio;
  std::int32_t label;
};

// The lanes whose pixel is a shadow of the component (mu, var): num = x.mu, den = mu.mu, then
// den > 0, num <= den, num >= tau den and sum_c (num mu_c - den x_c)^2 < d^2 var num num. (Vectors go
// in and out by reference: by value they change the ABI between the builds' targets.)
template <int C, int L>
AQV_INLINE void shadow_component(const ShadowConstants& s, const typename Lanes<L>::vf (&mu)[C], const typename Lanes<L>::vf& var,
                                 const typename Lanes<L>::vf (&x)[C], typename Lanes<L>::vi& shadow) {
  using vf = typename Lanes<L>::vf;
  using vi = typename Lanes<L>::vi;
  vf num = {}, den = {};
  AQV_UNROLL
  for (int c = 0; c < C; ++c) {
    num = num + x[c] * mu[c];
    den = den + mu[c] * mu[c];
  }
  const vi bright = (den > 0.0f) & (num <= den) & (num >= s.tau * den);
  vf dist = {};
  AQV_UNROLL
  for (int c = 0; c < C; ++c) {
    const vf e = num * mu[c] - den * x[c];
    dist = dist + e * e;
  }
  shadow = bright & (dist < s.match2 * var * num * num);
}

// The block's foreground lanes (mask bytes 255) as a -1/0 mask; false when there are none.
template <int L>
AQV_INLINE bool foreground_lanes(const std::uint8_t* dst, typename Lanes<L>::vi& foreground) {
  static_assert(L <= 8);
  std::uint64_t any = 0;
  std::memcpy(&any, dst, L);
  if (any == 0) return false;
  typename Lanes<L>::vi bytes;
  for (int l = 0; l < L; ++l) bytes[l] = dst[l];
  foreground = bytes == 255;
  return true;
}

template <int L>
AQV_INLINE void write_shadows(const ShadowConstants& s, const typename Lanes<L>::vi& shadow,
                              const typename Lanes<L>::vi& foreground, std::uint8_t* dst) {
  using vi = typename Lanes<L>::vi;
  const vi label = vi{} + s.label, bytes = shadow ? label : (foreground & 255);
  for (int l = 0; l < L; ++l) dst[l] = std::uint8_t(bytes[l]);
}

// GMM: the background components are j = 0, 1, ... while the weights sorted before j are <= T * total.
template <int K, int C, int L>
AQV_INLINE void gmm_shadow_lanes(const ShadowConstants& s, const GmmBlock<K, C, L>& m, const std::uint8_t* src,
                                 std::uint8_t* dst) {
  using vf = typename Lanes<L>::vf;
  using vi = typename Lanes<L>::vi;
  vi foreground;
  if (!foreground_lanes<L>(dst, foreground)) return;
  vf x[C];
  load_samples<C, L>(src, x);
  vf total = {};
  AQV_UNROLL
  for (int j = 0; j < K; ++j) total = total + m.w[j];
  vf before = {};
  vi open = foreground, shadow = {};
  AQV_UNROLL
  for (int j = 0; j < K; ++j) {
    open = open & ~(before > s.ratio * total);  // once past the background components, stays past
    vi of_j;
    shadow_component<C, L>(s, m.mu[j], m.var[j], x, of_j);
    shadow = shadow | (open & of_j);
    before = before + m.w[j];
  }
  write_shadows<L>(s, shadow, foreground, dst);
}

// GBM: its one component is the background.
template <int C, int L>
AQV_INLINE void gbm_shadow_lanes(const ShadowConstants& s, const typename Lanes<L>::vf (&mu)[C], const typename Lanes<L>::vf& var,
                                 const typename Lanes<L>::vf (&x)[C], std::uint8_t* dst) {
  typename Lanes<L>::vi foreground, shadow;
  if (!foreground_lanes<L>(dst, foreground)) return;
  shadow_component<C, L>(s, mu, var, x, shadow);
  shadow = shadow & foreground;
  write_shadows<L>(s, shadow, foreground, dst);
}

ShadowConstants shadow_constants(const BackgroundConstants& k) {
  return {k.shadow_tau, k.match2, k.ratio, std::int32_t(k.shadow_label)};
}

// GMM over a span's full blocks, G adjacent blocks at a time: their loads and stores are grouped plane
// by plane, so that each cache line of a plane is fetched and written once even when all the planes'
// lines fall into one cache set (planes of a multiple of 4 KiB: 640x480, 320x240, ...) and there are
// more planes than ways. Colour (20 planes at K = 4) takes G = 2 (640x480, one thread: 4.5 -> 3.6 ms);
// grey (12 planes) G = 1 (G = 2: 0.78 -> 0.91 ms).
template <int K, int C, int L, bool Learn, int G, bool Shadows = false>
AQV_INLINE void gmm_blocks(const Span& s, const Planes& p, const BackgroundConstants& k) {
  using vf = typename Lanes<L>::vf;
  GmmLanes<L> g;
  g.alpha = k.alpha;
  g.match2 = k.match2;
  g.ratio = k.ratio;
  g.var_min = k.var_min;
  g.zero = vf{};
  for (int l = 0; l < L; ++l) {
    g.var_min_v[l] = k.var_min;
    g.var0_v[l] = k.var0;
    g.weight0_v[l] = k.weight0;
  }
  const std::size_t n = p.n;
  float* const weight = p.weight;
  float* const variance = p.variance;
  float* const mean = p.mean;
  const std::uint8_t* const in = s.in;
  std::uint8_t* const out = s.out;
  [[maybe_unused]] const ShadowConstants shadows = shadow_constants(k);
  // H blocks from pixel `done` of the span on.
  auto run = [&](auto blocks, std::size_t done) __attribute__((always_inline)) {
    constexpr int H = decltype(blocks)::value;
    const std::size_t i = s.i0 + done;
    auto at = [&](float* plane, int q, int h) __attribute__((always_inline)) {
      return plane + std::size_t(q) * n + i + std::size_t(h * L);
    };
    GmmBlock<K, C, L> m[H];
    AQV_UNROLL
    for (int j = 0; j < K; ++j) {
      AQV_UNROLL
      for (int h = 0; h < H; ++h) std::memcpy(&m[h].w[j], at(weight, j, h), sizeof(vf));
      AQV_UNROLL
      for (int h = 0; h < H; ++h) std::memcpy(&m[h].var[j], at(variance, j, h), sizeof(vf));
      AQV_UNROLL
      for (int c = 0; c < C; ++c) {
        AQV_UNROLL
        for (int h = 0; h < H; ++h) std::memcpy(&m[h].mu[j][c], at(mean, j * C + c, h), sizeof(vf));
      }
    }
    AQV_UNROLL
    for (int h = 0; h < H; ++h) {
      const std::size_t q = done + std::size_t(h * L);
      gmm_update<K, C, L, Learn>(g, m[h], in + q * std::size_t(C), out + q);
      if constexpr (Shadows) gmm_shadow_lanes<K, C, L>(shadows, m[h], in + q * std::size_t(C), out + q);
    }
    if constexpr (Learn) {
      AQV_UNROLL
      for (int j = 0; j < K; ++j) {
        AQV_UNROLL
        for (int h = 0; h < H; ++h) std::memcpy(at(weight, j, h), &m[h].w[j], sizeof(vf));
        AQV_UNROLL
        for (int h = 0; h < H; ++h) std::memcpy(at(variance, j, h), &m[h].var[j], sizeof(vf));
        AQV_UNROLL
        for (int c = 0; c < C; ++c) {
          AQV_UNROLL
          for (int h = 0; h < H; ++h) std::memcpy(at(mean, j * C + c, h), &m[h].mu[j][c], sizeof(vf));
        }
      }
    }
  };
  std::size_t done = 0;  // pixels
  for (; done + std::size_t(G * L) <= s.count; done += std::size_t(G * L)) run(std::integral_constant<int, G>{}, done);
  if constexpr (G > 1)
    for (; done + std::size_t(L) <= s.count; done += std::size_t(L)) run(std::integral_constant<int, 1>{}, done);
}

// GBM, L pixels at a time (background.cl, AQV_BG_METHOD_GBM).
template <int C, int L, bool Learn, bool Shadows = false>
AQV_INLINE void gbm_blocks(const Span& s, const Planes& p, const BackgroundConstants& k) {
  using vf = typename Lanes<L>::vf;
  using vi = typename Lanes<L>::vi;
  const std::size_t n = p.n;
  float* const weight = p.weight;
  float* const variance = p.variance;
  float* const mean = p.mean;
  const std::uint8_t* const in = s.in;
  std::uint8_t* const out = s.out;
  const float alpha = k.alpha, match2 = k.match2, var_min = k.var_min, slow = k.alpha * k.foreground_factor;
  [[maybe_unused]] const ShadowConstants shadows = shadow_constants(k);
  vf zero = {}, one = {}, alpha_v = {}, slow_v = {}, var_min_v = {}, var0_v = {};
  for (int l = 0; l < L; ++l) {
    one[l] = 1.0f;
    alpha_v[l] = alpha;
    slow_v[l] = slow;
    var_min_v[l] = var_min;
    var0_v[l] = k.var0;
  }
  const std::size_t blocks = s.count / std::size_t(L);
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::size_t i = s.i0 + b * std::size_t(L);
    vf x[C];
    load_samples<C, L>(in + b * std::size_t(L * C), x);
    vf w, var, mu[C];
    std::memcpy(&w, weight + i, sizeof(vf));
    std::memcpy(&var, variance + i, sizeof(vf));
    AQV_UNROLL
    for (int c = 0; c < C; ++c) std::memcpy(&mu[c], mean + std::size_t(c) * n + i, sizeof(vf));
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
        mu[c] = first ? x[c] : m;
        std::memcpy(mean + std::size_t(c) * n + i, &mu[c], sizeof(vf));
      }
      vf v = var + rate * (d2 - var);
      v = v > var_min ? v : var_min_v;
      var = first ? var0_v : v;
      w = first ? one : w;
      std::memcpy(weight + i, &w, sizeof(vf));
      std::memcpy(variance + i, &var, sizeof(vf));
    }
    std::uint8_t* const dst = out + b * std::size_t(L);
    for (int l = 0; l < L; ++l) dst[l] = std::uint8_t(foreground[l]);
    if constexpr (Shadows) gbm_shadow_lanes<C, L>(shadows, mu, var, x, dst);
  }
}

// The span's full blocks, specialised on the model; returns false when no specialisation fits. The
// shadow specialisations are separate functions (run_shadow_blocks_*): inlined into the same function
// as the others they cost the shadows-off blocks 0.57 % more instructions (callgrind, AVX2 build,
// bench --stages gmm 640x480, 31 frames grey + colour: 1.2619e9 vs 1.2547e9); apart, the same count.
template <int L, bool Shadows = false>
AQV_INLINE bool run_blocks(const Span& s, const Planes& p, const BackgroundConstants& k) {
  const bool learn = k.alpha > 0.0f;
#define AQV_BG_CASE(KK, CC)                                            \
  if (k.components == KK && k.channels == CC) {                        \
    constexpr int group = CC == 1 ? 1 : 2;                             \
    if (learn) gmm_blocks<KK, CC, L, true, group, Shadows>(s, p, k);   \
    else gmm_blocks<KK, CC, L, false, group, Shadows>(s, p, k);        \
    return true;                                                       \
  }
  if (k.method == AQV_BG_METHOD_GMM) {
    AQV_BG_CASE(3, 1) AQV_BG_CASE(4, 1) AQV_BG_CASE(5, 1)
    AQV_BG_CASE(3, 3) AQV_BG_CASE(4, 3) AQV_BG_CASE(5, 3)
    return false;
  }
#undef AQV_BG_CASE
  if (k.channels == 1) {
    if (learn) gbm_blocks<1, L, true, Shadows>(s, p, k);
    else gbm_blocks<1, L, false, Shadows>(s, p, k);
    return true;
  }
  if (k.channels == 3) {
    if (learn) gbm_blocks<3, L, true, Shadows>(s, p, k);
    else gbm_blocks<3, L, false, Shadows>(s, p, k);
    return true;
  }
  return false;
}

using BlocksFn = bool (*)(const Span&, const Planes&, const BackgroundConstants&);

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define AQV_BG_X86 1
// 256-bit vectors with AVX-512's 32 registers: every plane of a block stays in a register.
__attribute__((target("avx512f,avx512vl"))) bool run_blocks_avx512(const Span& s, const Planes& p,
                                                                    const BackgroundConstants& k) {
  return run_blocks<8>(s, p, k);
}
// The same on 16 registers (some spills; still 1.5x faster than 4 lanes at 640x480).
__attribute__((target("avx2"))) bool run_blocks_avx2(const Span& s, const Planes& p, const BackgroundConstants& k) {
  return run_blocks<8>(s, p, k);
}
__attribute__((target("avx512f,avx512vl"))) bool run_shadow_blocks_avx512(const Span& s, const Planes& p,
                                                                           const BackgroundConstants& k) {
  return run_blocks<8, true>(s, p, k);
}
__attribute__((target("avx2"))) bool run_shadow_blocks_avx2(const Span& s, const Planes& p, const BackgroundConstants& k) {
  return run_blocks<8, true>(s, p, k);
}
#endif
bool run_blocks_baseline(const Span& s, const Planes& p, const BackgroundConstants& k) {
  return run_blocks<4>(s, p, k);
}
bool run_shadow_blocks_baseline(const Span& s, const Planes& p, const BackgroundConstants& k) {
  return run_blocks<4, true>(s, p, k);
}

struct BlocksImpl {
  BlocksFn fn;
  int lanes;
  BlocksFn shadow_fn;  // the same with shadows on
};

BlocksImpl pick_blocks() {
#if defined(AQV_BG_X86)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl"))
    return {run_blocks_avx512, 8, run_shadow_blocks_avx512};
  if (__builtin_cpu_supports("avx2")) return {run_blocks_avx2, 8, run_shadow_blocks_avx2};
#endif
  return {run_blocks_baseline, 4, run_shadow_blocks_baseline};
}

const BlocksImpl& blocks_impl() {
  static const BlocksImpl impl = pick_blocks();
  return impl;
}

// The reference's own code for pixels [from, count) of a span.
void run_scalar(const Span& s, std::size_t from, const Planes& p, const BackgroundConstants& k) {
  const int C = k.channels;
  float x[3];
  for (std::size_t q = from; q < s.count; ++q) {
    const std::size_t i = s.i0 + q;
    for (int c = 0; c < C; ++c) x[c] = float(s.in[q * std::size_t(C) + std::size_t(c)]);
    s.out[q] = reference::background_pixel(p.weight + i, p.variance + i, p.mean + i, p.n, x, k);
  }
}

void run_span(const Span& s, const Planes& p, const BackgroundConstants& k) {
  const BlocksImpl& impl = blocks_impl();
  std::size_t done = 0;
  if ((k.shadows ? impl.shadow_fn : impl.fn)(s, p, k)) done = s.count / std::size_t(impl.lanes) * std::size_t(impl.lanes);
  run_scalar(s, done, p, k);
}

}  // namespace

BackgroundRunner::BackgroundRunner(const BackgroundParams& params, const ImageDesc& frame, Arena& arena)
    : params_(params), state_(reference::make_background_state(params, frame)), arena_(arena) {}

// The rate was checked by BackgroundModel::set_learning_rate (host/src/ops/background_model.cpp).
void BackgroundRunner::set_learning_rate(float rate) { params_.learning_rate = rate; }

void BackgroundRunner::run(ConstImageView frame, ImageView mask) {
  auto& s = state_;
  const BackgroundConstants k = reference::background_constants(params_, s.channels, s.frames + 1);
  const std::size_t n = s.pixels();
  const Planes planes{s.weight.data(), s.variance.data(), s.mean.data(), n};
  const std::size_t C = std::size_t(s.channels), width = std::size_t(s.width);
  const bool contiguous = frame.stride_bytes == width * C && mask.stride_bytes == width;
  if (contiguous) {
    // Ranges of the flat index cut at a multiple of every block size; the last one holds the tail.
    // 4096 pixels a task (~10-30 us): the 160x120 mask of the pipeline is 5 tasks, so a worker that
    // wakes late still finds work, and a worker that never wakes costs nothing.
    constexpr std::size_t pixels_per_task = 4096;
    const int tasks = int((n + pixels_per_task - 1) / pixels_per_task);
    run_tasks(arena_, tasks, [&](int task) {
      const std::size_t i0 = std::size_t(task) * pixels_per_task, i1 = std::min(n, i0 + pixels_per_task);
      run_span(Span{frame.data + i0 * C, mask.data + i0, i0, i1 - i0}, planes, k);
    });
  } else {
    const int rows_per_task = std::max(1, int(4096 / std::max<std::size_t>(1, width)));
    run_tasks(arena_, (s.height + rows_per_task - 1) / rows_per_task, [&](int task) {
      for (int y = task * rows_per_task; y < std::min(s.height, (task + 1) * rows_per_task); ++y)
        run_span(Span{frame.row(y), mask.row(y), std::size_t(y) * width, width}, planes, k);
    });
  }
  if (k.alpha > 0.0f) ++s.frames;
}

namespace {

class CpuBackgroundModel final : public BackgroundModel {
 public:
  CpuBackgroundModel(CpuDevice& device, const Spec& spec)
      : BackgroundModel(spec), runner_(spec.params, spec.frame, device.arena()) {}
  void enqueue_read_state(Stream&, reference::BackgroundState& state) override { state = runner_.state(); }
  long long frames_learned() const override { return runner_.state().frames; }
  void restart_learning() override { runner_.state().frames = 0; }

 protected:
  void record(Stream&, const DeviceImage& frame, DeviceImage& mask) override {
    runner_.run(as_cpu(frame).pixels.view(), as_cpu(mask).pixels.view());
  }
  void record_write_state(Stream&, const reference::BackgroundState& state) override { runner_.state() = state; }
  void apply_learning_rate(float rate) override { runner_.set_learning_rate(rate); }

 private:
  BackgroundRunner runner_;
};

}  // namespace

std::unique_ptr<BackgroundModel> make(CpuDevice& device, const BackgroundModel::Spec& spec) {
  return std::make_unique<CpuBackgroundModel>(device, spec);
}

}  // namespace aquavis::cpu
