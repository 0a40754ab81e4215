// The CPU backend's network kernels for one instruction set, included by cpu_nn.cpp once per build
// (AVX-512, AVX2 + FMA, baseline) inside a `#pragma GCC target` region, so that every function and
// template instantiation here is compiled for it. The includer defines:
//   AQV_NN_NS   the namespace of this build
//   AQV_NN_L    floats per vector
//   AQV_NN_MR, AQV_NN_NV  the GEMM tile: output channels x vectors of pixels
//   AQV_NN_DW3, AQV_NN_DW5  depthwise output rows per register block
//   AQV_NN_FMA  fused multiply-add of vectors (a * b + c), AQV_NN_FMAF the same on floats
// and the shared declarations (GemmJob, DwJob, vector_activation, post) before it; the parameters are
// undefined again at the end of this file. Every sum is the
// reference's order of terms (with zero products for padding taps), fused or not as the build is the
// same in every lane and in the scalar tails, so a value never depends on where its pixel falls.
namespace AQV_NN_NS {

constexpr int L = AQV_NN_L;
constexpr int kGemmMR = AQV_NN_MR, kGemmNV = AQV_NN_NV;  // a GEMM tile: channels x vectors of pixels
constexpr int kDwRows3 = AQV_NN_DW3, kDwRows5 = AQV_NN_DW5;  // depthwise output rows per block (3x3, 5x5)
typedef float vf __attribute__((vector_size(L * sizeof(float))));
typedef std::int32_t vi __attribute__((vector_size(L * sizeof(std::int32_t))));

AQV_NN_INLINE vf load(const float* p) {
  vf v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
AQV_NN_INLINE void store(float* p, vf v) { std::memcpy(p, &v, sizeof v); }
// Lanes of a and b picked by mask (mask[l] < L: a[mask[l]], else b[mask[l] - L]): GCC's __builtin_shuffle.
// Clang has no form with a run-time mask, so a lane loop there (only the fuzz build uses Clang).
AQV_NN_INLINE vf shuffle2(vf a, vf b, vi mask) {
#if defined(__clang__)
  vf out;
  for (int l = 0; l < L; ++l) out[l] = mask[l] < L ? a[mask[l]] : b[mask[l] - L];
  return out;
#else
  return __builtin_shuffle(a, b, mask);
#endif
}
AQV_NN_INLINE vf splat(float x) { return x - vf{}; }  // x - 0 folds to a broadcast (and keeps -0)
AQV_NN_INLINE vf fma(vf a, vf b, vf c) { return AQV_NN_FMA(a, b, c); }
AQV_NN_INLINE float fmaf(float a, float b, float c) { return AQV_NN_FMAF(a, b, c); }

// reference::activate lane by lane for the activations that vectorise (vector_activation): std::max /
// min / clamp as libstdc++ writes them (the same selects, so -0 and NaN come out as the reference's).
// The others (sigmoid, exp) are left to a scalar pass over the stored sums (post): a call to exp in
// a tile's epilogue would clobber every vector register and spill its accumulators.
AQV_NN_INLINE vf activate(Activation a, vf x) {
  const vf zero = {}, one = zero + 1.0f, six = zero + 6.0f;
  switch (a) {
    case Activation::relu: return x < zero ? zero : x;
    case Activation::relu6: {
      const vf m = x < zero ? zero : x;
      return six < m ? six : m;
    }
    case Activation::hard_swish: {
      vf t = x * AQV_ACT_HARD_SLOPE + 0.5f;
      t = t < zero ? zero : (one < t ? one : t);
      return x * t;
    }
    case Activation::hard_sigmoid: {
      const vf t = x * AQV_ACT_HARD_SLOPE + 0.5f;
      return t < zero ? zero : (one < t ? one : t);
    }
    default: return x;  // none (and, unused, the scalar ones)
  }
}

// out = activate(sum + bias) (+ residual), `n` lanes of it (all when n == L).
AQV_NN_INLINE void finish(vf sum, float bias, Activation act, const float* res, float* out, int n = L) {
  vf v = activate(act, sum + bias);
  if (n == L) {
    if (res) v += load(res);
    store(out, v);
  } else {
    for (int l = 0; l < n; ++l) out[l] = res ? v[l] + res[l] : v[l];
  }
}
AQV_NN_INLINE void finish_scalar(float sum, float bias, Activation act, const float* res, float* out) {
  const float v = reference::activate(act, sum + bias);
  *out = res ? v + *res : v;
}

// ---- GEMM: out[m][p] = finish(sum_kk a[m][kk] * rows[kk][p]) -------------------------------------
// An MR x (NV vectors) tile of accumulators in registers; per kk, NV loads of the input row, MR
// broadcasts of weights and MR * NV fused multiply-adds.
template <int MR, int NV>
AQV_NN_INLINE void gemm_tile(const GemmJob& j, int m0, int p) {
  vf acc[MR][NV];
  AQV_NN_UNROLL for (int m = 0; m < MR; ++m) AQV_NN_UNROLL for (int v = 0; v < NV; ++v) acc[m][v] = vf{};
  const float* a = j.a + std::size_t(m0) * j.lda;
  for (int kk = 0; kk < j.K; ++kk) {
    const float* r = j.rows[kk] + p;
    vf b[NV];
    AQV_NN_UNROLL for (int v = 0; v < NV; ++v) b[v] = load(r + v * L);
    AQV_NN_UNROLL for (int m = 0; m < MR; ++m) {
      const vf w = splat(a[std::size_t(m) * j.lda + std::size_t(kk)]);
      AQV_NN_UNROLL for (int v = 0; v < NV; ++v) acc[m][v] = fma(w, b[v], acc[m][v]);
    }
  }
  AQV_NN_UNROLL for (int m = 0; m < MR; ++m) {
    const std::size_t at = std::size_t(m0 + m) * j.ldo + std::size_t(p);
    AQV_NN_UNROLL for (int v = 0; v < NV; ++v)
      finish(acc[m][v], j.bias[m0 + m], j.act, j.res ? j.res + at + v * L : nullptr, j.out + at + v * L);
  }
}

// Pixels [p, p1) (fewer than a vector) of channels [m0, m1), one at a time.
AQV_NN_INLINE void gemm_scalar(const GemmJob& j, int m0, int m1, int p, int p1) {
  for (int m = m0; m < m1; ++m) {
    const float* a = j.a + std::size_t(m) * j.lda;
    for (int q = p; q < p1; ++q) {
      float sum = 0.0f;
      for (int kk = 0; kk < j.K; ++kk) sum = fmaf(a[kk], j.rows[kk][q], sum);
      const std::size_t at = std::size_t(m) * j.ldo + std::size_t(q);
      finish_scalar(sum, j.bias[m], j.act, j.res ? j.res + at : nullptr, j.out + at);
    }
  }
}

template <int MR>
AQV_NN_INLINE void gemm_rows(const GemmJob& j, int m0, int p0, int p1) {
  int p = p0;
  for (; p + kGemmNV * L <= p1; p += kGemmNV * L) gemm_tile<MR, kGemmNV>(j, m0, p);
  for (; p + L <= p1; p += L) gemm_tile<MR, 1>(j, m0, p);
  if (p < p1) gemm_scalar(j, m0, m0 + MR, p, p1);
}

// Channels [m0, m1) x pixels [p0, p1) of the job: tiles of kGemmMR channels, the rest in one narrower.
void gemm_blocks(const GemmJob& j, int m0, int m1, int p0, int p1) {
  int m = m0;
  for (; m + kGemmMR <= m1; m += kGemmMR) gemm_rows<kGemmMR>(j, m, p0, p1);
  switch (m1 - m) {
    case 0: break;
#define AQV_NN_CASE(r) \
  case r: gemm_rows<r>(j, m, p0, p1); break;
    AQV_NN_CASE(1) AQV_NN_CASE(2) AQV_NN_CASE(3) AQV_NN_CASE(4) AQV_NN_CASE(5) AQV_NN_CASE(6) AQV_NN_CASE(7)
#undef AQV_NN_CASE
    default: gemm_rows<1>(j, m, p0, p1); break;  // not reached while kGemmMR <= 8
  }
}

void gemm(const GemmJob& j, int m0, int m1, int p0, int p1) {
  if (vector_activation(j.act)) return gemm_blocks(j, m0, m1, p0, p1);
  GemmJob sums = j;
  sums.act = Activation::none;
  sums.res = nullptr;
  gemm_blocks(sums, m0, m1, p0, p1);
  for (int m = m0; m < m1; ++m) post(j.act, j.out + std::size_t(m) * j.ldo, j.res ? j.res + std::size_t(m) * j.ldo : nullptr, p0, p1);
}

// ---- Phase planes -------------------------------------------------------------------------------
// Rows [r0, r0 + rows) of the zero-padded plane `src` (h x w, padded by `pad`) split by column phase:
// phase q holds padded columns q, q + s, q + 2s, ..., so a stride-s tap reads contiguous memory. Phase
// q's row r lands at dst + (q * rows + r - r0) * wq (wq a multiple of L); columns past the padded
// plane are zeros. Vector stores only (a call to memset / memcpy per short row cost more than the taps).

// line[0, n) = zeros, then line[pad, pad + count) = row[0, count).
AQV_NN_INLINE void padded_line(const float* row, int count, int pad, float* line, int n) {
  for (int u = 0; u < n; u += L) store(line + u, vf{});
  if (count >= L) {
    int x = 0;
    for (; x + L <= count; x += L) store(line + pad + x, load(row + x));
    if (x < count) store(line + pad + count - L, load(row + count - L));  // the last, overlapping
  } else {
    for (int x = 0; x < count; ++x) line[pad + x] = row[x];
  }
}

AQV_NN_INLINE vi lane_mask(int first, int step) {
  vi m;
  for (int l = 0; l < L; ++l) m[l] = first + step * l;
  return m;
}

template <int S>
AQV_NN_INLINE void phase_rows_s(const float* src, int h, int w, int pad, int r0, int rows, int wq, float* dst) {
  const std::size_t phase = std::size_t(rows) * std::size_t(wq);
  for (int r = r0; r < r0 + rows; ++r) {
    float* d = dst + std::size_t(r - r0) * std::size_t(wq);
    const int y = r - pad;
    if (y < 0 || y >= h) {
      for (int q = 0; q < S; ++q)
        for (int u = 0; u < wq; u += L) store(d + std::size_t(q) * phase + std::size_t(u), vf{});
      continue;
    }
    const float* row = src + std::size_t(y) * std::size_t(w);
    if constexpr (S == 1) {
      padded_line(row, std::max(0, std::min(w, wq - pad)), pad, d, wq);
    } else if constexpr (S == 2) {
      // Zeros where no vector lands, then the columns: two source vectors split into the phases per
      // step (only stores here: reading back a row just written in pieces stalls on store forwarding).
      float* d1 = d + phase;
      auto one = [&](int u) {
        const int x = 2 * u - pad;
        if (x >= 0 && x < w) d[u] = row[x];
        if (x + 1 >= 0 && x + 1 < w) d1[u] = row[x + 1];
      };
      const int u_lo = (pad + 1) / 2;                             // phase 0's first inside column (< L)
      const int u_max = std::min(wq - L, (w + pad - 2 * L) / 2);  // the last vector's start
      const bool vectors = u_max >= u_lo && w + pad - 2 * L >= 0;
      const int zero_from = vectors ? (u_max + L) / L * L : 0;
      store(d, vf{});
      store(d1, vf{});
      for (int u = zero_from; u < wq; u += L) {
        store(d + u, vf{});
        store(d1 + u, vf{});
      }
      for (int u = 0; u < std::min(u_lo, wq); ++u) one(u);
      int u_end = u_lo;
      if (vectors) {
        const vi even = lane_mask(0, 2), odd = lane_mask(1, 2);
        auto vec = [&](int u) {
          const float* from = row + (2 * u - pad);
          const vf a = load(from), b = load(from + L);
          store(d + u, shuffle2(a, b, even));
          store(d1 + u, shuffle2(a, b, odd));
        };
        for (int u = u_lo; u < u_max; u += L) vec(u);
        vec(u_max);
        u_end = u_max + L;
      }
      for (int u = u_end; u < wq && 2 * u - pad < w; ++u) one(u);
    } else {
      for (int q = 0; q < S; ++q)
        for (int u = 0; u < wq; ++u) {
          const int x = u * S + q - pad;
          d[std::size_t(q) * phase + std::size_t(u)] = x >= 0 && x < w ? row[x] : 0.0f;
        }
    }
  }
}
void phase_rows(const float* src, int h, int w, int pad, int s, int r0, int rows, int wq, float* dst) {
  switch (s) {
    case 1: phase_rows_s<1>(src, h, w, pad, r0, rows, wq, dst); break;
    case 2: phase_rows_s<2>(src, h, w, pad, r0, rows, wq, dst); break;
    case 3: phase_rows_s<3>(src, h, w, pad, r0, rows, wq, dst); break;
    default: phase_rows_s<4>(src, h, w, pad, r0, rows, wq, dst); break;
  }
}

// ---- Depthwise ----------------------------------------------------------------------------------
// R output rows of one channel at column x from its phase planes, the K x K taps unrolled: each input
// vector (padded row r, tap column t) is loaded once and used by every output row it reaches, the
// weights broadcast once per channel. Each output's sum runs over rows i, then columns t: the
// reference's order.
template <int K, int S, int R>
AQV_NN_INLINE void dw_block(const DwJob& j, const vf* wv, int y0, int x) {
  const std::size_t phase = std::size_t(j.rows) * std::size_t(j.wq);
  const float* base = j.planes + std::size_t(y0 * S) * std::size_t(j.wq) + std::size_t(x);
  vf acc[R];
  AQV_NN_UNROLL for (int yy = 0; yy < R; ++yy) acc[yy] = vf{};
  AQV_NN_UNROLL for (int r = 0; r < (R - 1) * S + K; ++r)
    AQV_NN_UNROLL for (int t = 0; t < K; ++t) {
      const vf v = load(base + std::size_t(r) * std::size_t(j.wq) + std::size_t(t % S) * phase + std::size_t(t / S));
      AQV_NN_UNROLL for (int yy = 0; yy < R; ++yy) {
        const int i = r - yy * S;
        if (i >= 0 && i < K) acc[yy] = fma(wv[i * K + t], v, acc[yy]);
      }
    }
  const int n = std::min(L, j.ow - x);
  AQV_NN_UNROLL for (int yy = 0; yy < R; ++yy) {
    const std::size_t at = std::size_t(y0 + yy) * std::size_t(j.ow) + std::size_t(x);
    finish(acc[yy], j.bias, j.act, j.res ? j.res + at : nullptr, j.out + at, n);
  }
}

template <int K, int S, int R>
void dw_rows(const DwJob& j) {
  vf wv[K * K];
  AQV_NN_UNROLL for (int i = 0; i < K * K; ++i) wv[i] = splat(j.w[i]);
  int y = 0;
  for (; y + R <= j.oh; y += R)
    for (int x = 0; x < j.ow; x += L) dw_block<K, S, R>(j, wv, y, x);
  for (; y < j.oh; ++y)
    for (int x = 0; x < j.ow; x += L) dw_block<K, S, 1>(j, wv, y, x);
}

// Any kernel and stride: one output vector at a time, the taps looped.
void dw_rows_any(const DwJob& j) {
  const int k = j.k, s = j.s;
  const std::size_t phase = std::size_t(j.rows) * std::size_t(j.wq);
  for (int y = 0; y < j.oh; ++y) {
    const float* base = j.planes + std::size_t(y * s) * std::size_t(j.wq);
    for (int x = 0; x < j.ow; x += L) {
      vf acc = {};
      for (int i = 0; i < k; ++i) {
        const float* row = base + std::size_t(i) * std::size_t(j.wq) + std::size_t(x);
        for (int t = 0; t < k; ++t) acc = fma(splat(j.w[i * k + t]), load(row + std::size_t(t % s) * phase + std::size_t(t / s)), acc);
      }
      const std::size_t at = std::size_t(y) * std::size_t(j.ow) + std::size_t(x);
      finish(acc, j.bias, j.act, j.res ? j.res + at : nullptr, j.out + at, std::min(L, j.ow - x));
    }
  }
}

void depthwise_rows(const DwJob& j) {
  if (j.k == 3 && j.s == 1) return dw_rows<3, 1, kDwRows3>(j);
  if (j.k == 3 && j.s == 2) return dw_rows<3, 2, kDwRows3>(j);
  if (j.k == 5 && j.s == 1) return dw_rows<5, 1, kDwRows5>(j);
  if (j.k == 5 && j.s == 2) return dw_rows<5, 2, kDwRows5>(j);
  dw_rows_any(j);
}

void depthwise(const DwJob& j) {
  if (vector_activation(j.act)) return depthwise_rows(j);
  DwJob sums = j;
  sums.act = Activation::none;
  sums.res = nullptr;
  depthwise_rows(sums);
  post(j.act, j.out, j.res, 0, j.oh * j.ow);
}

// ---- Squeeze-excite pieces ------------------------------------------------------------------------
// sum[c] = x[c][0] + x[c][1] + ... + x[c][n - 1] in that order, L channels at a time: a lane per
// channel, each L x L block (L channels x L pixels) transposed in registers so that step i adds pixel
// i of every channel at once; the pixels and channels that fill no block by scalar chains.
constexpr int kStages = L == 16 ? 4 : L == 8 ? 3 : L == 4 ? 2 : 1;  // log2(L)
struct TransposeMasks {
  vi lo[kStages], hi[kStages];  // stage st pairs rows r and r + b, b = L >> (st + 1)
  TransposeMasks() {
    for (int st = 0; st < kStages; ++st) {
      const int b = L >> (st + 1);
      for (int l = 0; l < L; ++l) {
        lo[st][l] = (l & b) ? L + l - b : l;
        hi[st][l] = (l & b) ? L + l : l + b;
      }
    }
  }
};
AQV_NN_INLINE void transpose(vf (&v)[L], const TransposeMasks& m) {
  AQV_NN_UNROLL for (int st = 0; st < kStages; ++st) {
    const int b = L >> (st + 1);
    const vi lo = m.lo[st], hi = m.hi[st];
    AQV_NN_UNROLL for (int r = 0; r < L; ++r)
      if ((r & b) == 0) {
        const vf a = v[r], c = v[r + b];
        v[r] = shuffle2(a, c, lo);
        v[r + b] = shuffle2(a, c, hi);
      }
  }
}
void channel_sums(const float* x, int channels, int n, float* sum) {
  static_assert((1 << kStages) == L, "L is a power of two up to 16");
  const TransposeMasks masks;
  int c = 0;
  for (; c + L <= channels; c += L) {
    const float* rows = x + std::size_t(c) * std::size_t(n);
    vf acc = {};
    int i = 0;
    for (; i + L <= n; i += L) {
      vf v[L];
      AQV_NN_UNROLL for (int l = 0; l < L; ++l) v[l] = load(rows + std::size_t(l) * std::size_t(n) + std::size_t(i));
      transpose(v, masks);
      AQV_NN_UNROLL for (int l = 0; l < L; ++l) acc += v[l];
    }
    for (int l = 0; l < L; ++l) {
      float t = acc[l];
      for (int q = i; q < n; ++q) t += rows[std::size_t(l) * std::size_t(n) + std::size_t(q)];
      sum[c + l] = t;
    }
  }
  for (; c < channels; ++c) {
    float t = 0.0f;
    for (int i = 0; i < n; ++i) t += x[std::size_t(c) * std::size_t(n) + std::size_t(i)];
    sum[c] = t;
  }
}
// The dot product of two float rows of n.
float dot(const float* a, const float* b, int n) {
  vf acc = {};
  int i = 0;
  for (; i + L <= n; i += L) acc = fma(load(a + i), load(b + i), acc);
  float total = 0.0f;
  for (int l = 0; l < L; ++l) total += acc[l];
  for (; i < n; ++i) total = fmaf(a[i], b[i], total);
  return total;
}
// dst = activate(after, src * gate), n floats.
void scale(const float* src, float gate, Activation after, float* dst, int n) {
  int i = 0;
  if (!vector_activation(after)) {
    for (; i < n; ++i) dst[i] = reference::activate(after, src[i] * gate);
    return;
  }
  const vf g = splat(gate);
  for (; i + L <= n; i += L) store(dst + i, activate(after, load(src + i) * g));
  for (; i < n; ++i) dst[i] = reference::activate(after, src[i] * gate);
}

}  // namespace AQV_NN_NS

#undef AQV_NN_NS
#undef AQV_NN_L
#undef AQV_NN_MR
#undef AQV_NN_NV
#undef AQV_NN_DW3
#undef AQV_NN_DW5
#undef AQV_NN_FMA
#undef AQV_NN_FMAF
