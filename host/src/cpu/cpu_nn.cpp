// The CPU backend's network ops: conv2d and squeeze-excite on tensors in host memory.
//
// conv2d takes one of three paths by the plan's shape, each vectorised along the pixels of a row:
// - pointwise (1x1, stride 1, no padding, groups of > 1 channel): a GEMM per group, out[oc][pixel] =
//   sum_c w[oc][c] x in[c][pixel] over the whole map, in register tiles of MR output channels x NV
//   vectors of pixels (the weights broadcast from their rows as they are, each input vector loaded
//   once per tile and used MR times; no repacking, so nothing depends on the weights staying put);
// - dense / grouped k x k: the same GEMM per output row, its K = c x k x k input rows read straight from
//   the input's zero-padded "phase planes" (phase q of a stride-s plane holds its padded columns q, q + s,
//   q + 2s, ..., so every tap of a row is a contiguous run) of the task's band of rows;
// - depthwise (one input channel per group): per channel its phase planes in L1-sized bands of rows,
//   then blocks of R output rows x one vector, the k x k taps unrolled (3x3 and 5x5 at strides 1 and 2),
//   each input vector loaded once per block and used by every row it reaches.
// Bias, activation (none / relu / relu6 / hard-swish / hard-sigmoid in vectors; sigmoid and exp in a
// scalar pass over the stored sums) and residual are applied to the accumulators before the one store.
// Summation order: per output the reference's (input channel, kernel row, kernel column), with zero
// products for padding taps and fused multiply-adds in the AVX builds: equal on integer data, within
// tolerance otherwise (docs/numerics.md, "Network ops"). Three builds of the kernels
// (cpu_nn_kernels.inc, included once per `#pragma GCC target` region: intrinsics' FMA need the target
// on every template instantiation, which an always_inline template under a target() wrapper does not
// get), picked once at run time: AVX-512 (16 lanes, 8 x 2 tiles), AVX2 + FMA (8 lanes, 4 x 3 tiles:
// 16 registers), the baseline (4 lanes, no FMA). Threads: TBB tasks (cpu_threads.hpp) over blocks of
// (output channels x pixels), bands of rows or channels, by estimated time (kParallelMacs below).
//
// Measured on this 2-vCPU AMD EPYC (AVX-512), one thread, NanoTrack v2's per-frame layer shapes, us
// per call (median of 300), the tap-by-tap plane loop this replaced -> now:
//   pointwise 96->96 16x16 relu6 (10 a frame)   446 -> 20 (243 GFLOP/s)
//   pointwise 16->72 64x64 relu                1690 -> 70 (K = 16: the epilogue and the 1.2 MB output)
//   pointwise 40->240 / 240->40+res 16x16       531 / 427 -> 23 / 20
//   stem 3->16 3x3 s2 255 -> 128, hard-swish   1913 -> 96
//   depthwise 96 3x3 16x16 (10 a frame)          68 -> 9.2
//   depthwise 240 5x5 16x16                     357 -> 35
//   depthwise 16 3x3 s2 128 / 72 3x3 s2 64      345 / 409 -> 40 / 42
//   depthwise 96 5x5 s2 32                      201 -> 25
//   the 17 shapes times their count per frame: 13.8 -> 0.83 ms.
// What chose the details (same runs): accumulators spilled to the stack while the epilogue could call
// exp (every vector register is call-clobbered): 96->96 63 -> 25 us once sigmoid / exp moved to the
// scalar pass. Tiles 8 x 2 vectors 20.1 us, 12 x 2 19.6, 8 x 3 20.3, 4 x 4 25.9 (96->96): 8 x 2, which
// divides every channel count of the network but the head's 4 and 2. Depthwise 3x3 rows per block 8
// against 6: 8.5 against 10.6 us (96 ch); 5x5 4 against 2: 32 against 43 us (240 ch). Stride-2 phase
// rows built through a padded line read back at once stalled on store forwarding: 72 ch 3x3 s2 94 ->
// 53 us with only stores; zeroing only where no vector lands 45 -> 35; bands of <= 16 KiB 96 ch 5x5 s2
// 25 -> 19. AVX2 build: 96->96 39 us, the baseline 104 us. Squeeze-excite (the reference's code ->
// this): 240 ch 16x16 95 -> 15 us, 16 ch 64x64 85 -> 10; its means in order by transposes cost
// 2 (240 ch) and 4.6 us (16 ch) over partial sums in lanes, ~12 us a frame, for 18x closer features.
// Two threads when the other core was free: 96->96 12.7 us, the stem 50 us (1.6-1.9x); on this shared
// VM it was mostly busy, and ops under ~8 us stay on the caller.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

#include "aquavis/ops/conv2d.hpp"
#include "aquavis/ops/squeeze_excite.hpp"
#include "cpu_device.hpp"
#include "cpu_siam.hpp"
#include "cpu_threads.hpp"

#if defined(__GNUC__)
#define AQV_NN_INLINE __attribute__((always_inline)) inline
#define AQV_NN_UNROLL _Pragma("GCC unroll 32")
#else
#define AQV_NN_INLINE inline
#define AQV_NN_UNROLL
#endif

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define AQV_NN_X86 1
#include <immintrin.h>
#endif

namespace aquavis::cpu {
namespace {

using reference::Activation;

// Rows [0, M) x pixels [0, P) of one GEMM: row m's weights at a + m * lda (K of them), input row kk's
// pixel p at rows[kk][p], output (and residual) row m at out + m * ldo.
struct GemmJob {
  const float* a;
  std::size_t lda;
  const float* const* rows;
  int K;
  const float* bias;
  float* out;
  const float* res;  // or null
  std::size_t ldo;
  Activation act;
};

// One depthwise channel: its phase planes (phase q, row r at planes + (q * rows + r) * wq, row 0 the
// first padded row), k x k weights, output plane oh x ow.
struct DwJob {
  const float* planes;
  int rows, wq;
  int k, s, oh, ow;
  const float* w;
  float bias;
  float* out;
  const float* res;  // or null
  Activation act;
};

// The activations the kernels apply in vectors; the others run in post() over the stored sums.
constexpr bool vector_activation(Activation a) {
  return a == Activation::none || a == Activation::relu || a == Activation::relu6 || a == Activation::hard_swish ||
         a == Activation::hard_sigmoid;
}
// out[p] = activate(act, out[p]) (+ res[p]) for p in [p0, p1).
void post(Activation act, float* out, const float* res, int p0, int p1) {
  for (int q = p0; q < p1; ++q) {
    const float v = reference::activate(act, out[q]);
    out[q] = res ? v + res[q] : v;
  }
}

#if defined(AQV_NN_X86)
#pragma GCC push_options
#pragma GCC target("avx512f,avx512vl,avx512dq,fma")
#define AQV_NN_NS avx512
#define AQV_NN_L 16
#define AQV_NN_MR 8
#define AQV_NN_NV 2
#define AQV_NN_DW3 8
#define AQV_NN_DW5 4
#define AQV_NN_FMA _mm512_fmadd_ps
#define AQV_NN_FMAF __builtin_fmaf
#include "cpu_nn_kernels.inc"
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx2,fma")
#define AQV_NN_NS avx2
#define AQV_NN_L 8
#define AQV_NN_MR 4
#define AQV_NN_NV 3
#define AQV_NN_DW3 2
#define AQV_NN_DW5 2
#define AQV_NN_FMA _mm256_fmadd_ps
#define AQV_NN_FMAF __builtin_fmaf
#include "cpu_nn_kernels.inc"
#pragma GCC pop_options
#endif

#define AQV_NN_NS baseline
#define AQV_NN_L 4
#define AQV_NN_MR 4
#define AQV_NN_NV 2
#define AQV_NN_DW3 2
#define AQV_NN_DW5 2
#define AQV_NN_FMA(a, b, c) ((a) * (b) + (c))
#define AQV_NN_FMAF(a, b, c) ((a) * (b) + (c))
#include "cpu_nn_kernels.inc"

struct Kernels {
  void (*gemm)(const GemmJob&, int m0, int m1, int p0, int p1);
  void (*phase_rows)(const float* src, int h, int w, int pad, int s, int r0, int rows, int wq, float* dst);
  void (*depthwise)(const DwJob&);
  void (*channel_sums)(const float* x, int channels, int n, float* sum);
  float (*dot)(const float*, const float*, int);
  void (*scale)(const float*, float, Activation, float*, int);
  int lanes, mr, nr;  // vector width, GEMM tile (channels, pixels)
};

#define AQV_NN_KERNELS(ns) \
  Kernels { ns::gemm, ns::phase_rows, ns::depthwise, ns::channel_sums, ns::dot, ns::scale, ns::L, ns::kGemmMR, ns::kGemmNV * ns::L }

Kernels pick_kernels() {
#if defined(AQV_NN_X86)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512dq"))
    return AQV_NN_KERNELS(avx512);
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return AQV_NN_KERNELS(avx2);
#endif
  return AQV_NN_KERNELS(baseline);
}

const Kernels& kernels() {
  static const Kernels k = pick_kernels();
  return k;
}

// Threads by estimated time: the GEMM paths run ~100 multiply-adds per ns on one core (AVX-512),
// depthwise ~25 (kDepthwiseCost x). Work under kParallelMacs GEMM-equivalents (~8 us) stays on the
// caller -- a worker's wake-up and the tasks' hand-offs cost microseconds, and on a loaded machine the
// other core is often not there -- and above it tasks of about kTaskMacs (~4 us) each.
constexpr long long kParallelMacs = 800000;
constexpr long long kTaskMacs = 400000;
constexpr long long kDepthwiseCost = 4;
// A depthwise band's phase planes: at most this many floats (16 KiB: L1 holds them and the weights).
constexpr int kBandFloats = 4096;

int task_count(long long macs, long long units) {
  if (macs < kParallelMacs) return 1;
  return int(std::max(1LL, std::min(units, (macs + kTaskMacs - 1) / kTaskMacs)));
}

template <class Fn>
void run(Arena& arena, int tasks, const Fn& fn) {
  if (tasks <= 1) {
    for (int t = 0; t < tasks; ++t) fn(t);
  } else {
    run_tasks(arena, tasks, fn);
  }
}

// A scratch buffer of the calling thread, grown as needed: a task's own (it runs to its end on its thread).
float* scratch(std::size_t floats) {
  thread_local std::vector<float> buffer;
  if (buffer.size() < floats) buffer.resize(floats);
  return buffer.data();
}

// [lo, hi) of part `i` of `parts` of `n` units (in blocks of `block`, the last one partial).
void split(int n, int block, int parts, int i, int& lo, int& hi) {
  const int blocks = (n + block - 1) / block;
  lo = std::min(n, int((long long)blocks * i / parts) * block);
  hi = std::min(n, int((long long)blocks * (i + 1) / parts) * block);
}

class CpuConv2d final : public Conv2d {
 public:
  CpuConv2d(CpuDevice& device, const Spec& spec) : Conv2d(spec), arena_(device.arena()) {}

 protected:
  void record(Stream&, const DeviceTensor& input, const DeviceTensor& weights, const DeviceTensor& bias, DeviceTensor& out,
              const DeviceTensor* residual) override {
    const float* in = as_cpu(input).values.data();
    const float* w = as_cpu(weights).values.data();
    const float* b = as_cpu(bias).values.data();
    const float* r = residual ? as_cpu(*residual).values.data() : nullptr;
    float* o = as_cpu(out).values.data();
    const reference::Conv2dPlan& p = plan();
    if (p.in_channels == p.groups) depthwise(in, w, b, r, o);
    else if (p.kernel == 1 && p.stride == 1 && p.pad == 0) pointwise(in, w, b, r, o);
    else dense(in, w, b, r, o);
  }

 private:
  long long macs() const {
    const reference::Conv2dPlan& p = plan();
    return (long long)p.count * p.out_channels * p.out_height() * p.out_width() * (p.in_channels / p.groups) * p.kernel * p.kernel;
  }

  // 1x1, stride 1, no padding: per (map, group) one GEMM over the whole plane.
  void pointwise(const float* in, const float* w, const float* b, const float* r, float* o) {
    const reference::Conv2dPlan& p = plan();
    const Kernels& kn = kernels();
    const int pgi = p.in_channels / p.groups, pgo = p.out_channels / p.groups, P = p.in_height * p.in_width;
    const int G = p.count * p.groups;
    const std::size_t plane = std::size_t(P);
    // The op's own table (not the thread's: while this thread waits for the tasks, TBB may run other
    // work of the arena on it).
    rows_.resize(std::size_t(p.count) * std::size_t(p.in_channels));
    const float** rows = rows_.data();
    for (int c = 0; c < p.count * p.in_channels; ++c) rows[c] = in + std::size_t(c) * plane;
    const int mb = (pgo + kn.mr - 1) / kn.mr, pb = (P + kn.nr - 1) / kn.nr;
    const int tasks = task_count(macs(), (long long)G * mb * pb);
    // Split each (map, group) into ms x ps parts: channels first (each task reads all of its input).
    const int per = (tasks + G - 1) / G, ms = std::min(mb, per), ps = std::min(pb, (per + ms - 1) / ms);
    run(arena_, G * ms * ps, [&](int t) {
      const int ng = t / (ms * ps), mi = (t / ps) % ms, pi = t % ps;
      const int n = ng / p.groups, g = ng % p.groups;
      const std::size_t first_out = std::size_t(n) * std::size_t(p.out_channels) + std::size_t(g) * std::size_t(pgo);
      const GemmJob job{w + std::size_t(g) * std::size_t(pgo) * std::size_t(pgi), std::size_t(pgi),
                        rows + std::size_t(n) * std::size_t(p.in_channels) + std::size_t(g) * std::size_t(pgi), pgi,
                        b + std::size_t(g) * std::size_t(pgo), o + first_out * plane, r ? r + first_out * plane : nullptr,
                        plane, p.activation};
      int m0, m1, p0, p1;
      split(pgo, kn.mr, ms, mi, m0, m1);
      split(P, kn.nr, ps, pi, p0, p1);
      if (m0 < m1 && p0 < p1) kn.gemm(job, m0, m1, p0, p1);
    });
  }

  // Dense or grouped k x k (or strided / padded 1x1): tasks over bands of output rows, each with the
  // phase planes of its band's input rows; per output row and group one GEMM, K = channels x k x k.
  void dense(const float* in, const float* w, const float* b, const float* r, float* o) {
    const reference::Conv2dPlan& p = plan();
    const Kernels& kn = kernels();
    const int pgi = p.in_channels / p.groups, pgo = p.out_channels / p.groups;
    const int k = p.kernel, s = p.stride, oh = p.out_height(), ow = p.out_width(), K = pgi * k * k;
    const int wq = (ow + (k - 1) / s + kn.lanes - 1) / kn.lanes * kn.lanes;  // a multiple of the vector
    const std::size_t plane_in = std::size_t(p.in_height) * std::size_t(p.in_width), plane_out = std::size_t(oh) * std::size_t(ow);
    const int tasks = task_count(macs(), (long long)p.count * oh);
    const int bands = std::max(1, tasks / p.count), band = (oh + bands - 1) / bands;
    run(arena_, p.count * bands, [&](int t) {
      const int n = t / bands, y0 = (t % bands) * band, y1 = std::min(oh, y0 + band);
      if (y0 >= y1) return;
      const int rows = (y1 - y0 - 1) * s + k;  // padded input rows of the band
      const std::size_t channel = std::size_t(s) * std::size_t(rows) * std::size_t(wq);
      float* planes = scratch(std::size_t(p.in_channels) * channel);
      const float** table = scratch_rows(std::size_t(K));
      for (int c = 0; c < p.in_channels; ++c)
        kn.phase_rows(in + (std::size_t(n) * std::size_t(p.in_channels) + std::size_t(c)) * plane_in, p.in_height, p.in_width,
                      p.pad, s, y0 * s, rows, wq, planes + std::size_t(c) * channel);
      for (int y = y0; y < y1; ++y)
        for (int g = 0; g < p.groups; ++g) {
          for (int c = 0; c < pgi; ++c)
            for (int i = 0; i < k; ++i)
              for (int j = 0; j < k; ++j)
                table[(c * k + i) * k + j] = planes + std::size_t(g * pgi + c) * channel +
                                             (std::size_t(j % s) * std::size_t(rows) + std::size_t((y - y0) * s + i)) * std::size_t(wq) +
                                             std::size_t(j / s);
          const std::size_t at = (std::size_t(n) * std::size_t(p.out_channels) + std::size_t(g) * std::size_t(pgo)) * plane_out +
                                 std::size_t(y) * std::size_t(ow);
          const GemmJob job{w + std::size_t(g) * std::size_t(pgo) * std::size_t(K), std::size_t(K), table, K,
                            b + std::size_t(g) * std::size_t(pgo), o + at, r ? r + at : nullptr, plane_out, p.activation};
          kn.gemm(job, 0, pgo, 0, ow);
        }
    });
  }

  // One input channel per group: tasks over output channels; each input channel in bands of output
  // rows whose phase planes stay in L1 (kBandFloats), each band built once for all the channels
  // that read it (a depth multiplier's).
  void depthwise(const float* in, const float* w, const float* b, const float* r, float* o) {
    const reference::Conv2dPlan& p = plan();
    const Kernels& kn = kernels();
    const int pgo = p.out_channels / p.groups, k = p.kernel, s = p.stride, oh = p.out_height(), ow = p.out_width();
    const int wq = ((ow + kn.lanes - 1) / kn.lanes * kn.lanes + (k - 1) / s + kn.lanes - 1) / kn.lanes * kn.lanes;
    int band = std::max(1, (kBandFloats / (s * wq) - k) / s + 1);
    if (band >= 8) band -= band % 8;  // whole register blocks of rows
    band = std::min(band, oh);
    const int band_rows = (band - 1) * s + k;
    const std::size_t plane_in = std::size_t(p.in_height) * std::size_t(p.in_width), plane_out = std::size_t(oh) * std::size_t(ow);
    const int channels = p.count * p.out_channels;
    const int tasks = task_count(macs() * kDepthwiseCost, channels);
    run(arena_, tasks, [&](int t) {
      int c0, c1;
      split(channels, 1, tasks, t, c0, c1);
      float* planes = scratch(std::size_t(s) * std::size_t(band_rows) * std::size_t(wq));
      for (int c = c0; c < c1;) {
        const int src = (c / p.out_channels) * p.in_channels + (c % p.out_channels) / pgo;
        int c_end = c + 1;  // the task's channels that read src
        while (c_end < c1 && (c_end / p.out_channels) * p.in_channels + (c_end % p.out_channels) / pgo == src) ++c_end;
        for (int y0 = 0; y0 < oh; y0 += band) {
          const int y1 = std::min(oh, y0 + band), rows = (y1 - y0 - 1) * s + k;
          kn.phase_rows(in + std::size_t(src) * plane_in, p.in_height, p.in_width, p.pad, s, y0 * s, rows, wq, planes);
          for (int cc = c; cc < c_end; ++cc) {
            const int oc = cc % p.out_channels;
            const std::size_t at = std::size_t(cc) * plane_out + std::size_t(y0) * std::size_t(ow);
            const DwJob job{planes, rows, wq, k, s, y1 - y0, ow, w + std::size_t(oc) * std::size_t(k * k), b[oc], o + at,
                            r ? r + at : nullptr, p.activation};
            kn.depthwise(job);
          }
        }
        c = c_end;
      }
    });
  }

  // A dense task's table of row pointers (of its thread, used only within the task).
  static const float** scratch_rows(std::size_t n) {
    thread_local std::vector<const float*> table;
    if (table.size() < n) table.resize(n);
    return table.data();
  }

  Arena& arena_;
  std::vector<const float*> rows_;  // the pointwise path's input rows
};

// Squeeze-excite: the means summed in the reference's order (and OpenCV DNN's: summed in lanes instead,
// the network's features moved 18x further from DNN's, 7.4e-5 against 4.1e-6 relative over the shared
// sequences), a lane per channel; the two small layers and the gating vectorised (their sums reordered:
// within the contract's tolerance, docs/numerics.md).
class CpuSqueezeExcite final : public SqueezeExcite {
 public:
  explicit CpuSqueezeExcite(const Spec& spec) : SqueezeExcite(spec) {}

 protected:
  void record(Stream&, const DeviceTensor& input, const DeviceTensor& fc1, const DeviceTensor& fc1_bias, const DeviceTensor& fc2,
              const DeviceTensor& fc2_bias, DeviceTensor& out) override {
    const reference::SqueezeExcitePlan& p = plan();
    const Kernels& kn = kernels();
    const int C = p.channels, J = p.hidden, HW = p.height * p.width;
    const float* w1 = as_cpu(fc1).values.data();
    const float* b1 = as_cpu(fc1_bias).values.data();
    const float* w2 = as_cpu(fc2).values.data();
    const float* b2 = as_cpu(fc2_bias).values.data();
    mean_.resize(std::size_t(C));
    hidden_.resize(std::size_t(J));
    for (int n = 0; n < p.count; ++n) {
      const float* in = as_cpu(input).values.data() + std::size_t(n) * std::size_t(C) * std::size_t(HW);
      float* o = as_cpu(out).values.data() + std::size_t(n) * std::size_t(C) * std::size_t(HW);
      kn.channel_sums(in, C, HW, mean_.data());
      for (int c = 0; c < C; ++c) mean_[std::size_t(c)] /= float(HW);
      for (int j = 0; j < J; ++j)
        hidden_[std::size_t(j)] =
            reference::activate(Activation::relu, kn.dot(w1 + std::size_t(j) * std::size_t(C), mean_.data(), C) + b1[j]);
      for (int c = 0; c < C; ++c) {
        const float gate = reference::activate(p.gate, kn.dot(w2 + std::size_t(c) * std::size_t(J), hidden_.data(), J) + b2[c]);
        kn.scale(in + std::size_t(c) * std::size_t(HW), gate, p.after, o + std::size_t(c) * std::size_t(HW), HW);
      }
    }
  }

 private:
  std::vector<float> mean_, hidden_;
};

}  // namespace

std::unique_ptr<Conv2d> make(CpuDevice& device, const Conv2d::Spec& spec) { return std::make_unique<CpuConv2d>(device, spec); }
std::unique_ptr<SqueezeExcite> make(CpuDevice&, const SqueezeExcite::Spec& spec) {
  return std::make_unique<CpuSqueezeExcite>(spec);
}

}  // namespace aquavis::cpu
