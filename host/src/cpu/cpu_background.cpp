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
#include <new>

#include "aquavis/error.hpp"
#include "cpu_device.hpp"
#include "cpu_threads.hpp"

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define AQV_BG_X86 1
#include <immintrin.h>
#elif defined(__SSE2__)
#include <emmintrin.h>
#endif

#if defined(__GNUC__)
#define AQV_INLINE __attribute__((always_inline)) inline
// Loops over components, channels and sort steps unrolled before GCC's scalar replacement, so that the
// per-block arrays are registers, not stack slots (32: also the prefetch of a block's up to 25 lines).
#define AQV_UNROLL _Pragma("GCC unroll 32")
#else
#define AQV_INLINE inline
#define AQV_UNROLL
#endif

namespace aquavis::cpu {
namespace {

using reference::BackgroundConstants;

// The block kernels, once per build (cpu_background_blocks.inc).
#if defined(AQV_BG_X86)
#pragma GCC push_options
#pragma GCC target("avx512f,avx512vl,avx512dq,avx512bw")
namespace avx512 {
constexpr int kLanes = 16;
#define AQV_BG_ISA 512
#include "cpu_background_blocks.inc"
#undef AQV_BG_ISA
}  // namespace avx512
#pragma GCC pop_options
#pragma GCC push_options
#pragma GCC target("avx2")
namespace avx2 {
constexpr int kLanes = 8;
#define AQV_BG_ISA 2
#include "cpu_background_blocks.inc"
#undef AQV_BG_ISA
}  // namespace avx2
#pragma GCC pop_options
#endif
namespace baseline {
constexpr int kLanes = 4;
#define AQV_BG_ISA 0
#include "cpu_background_blocks.inc"
#undef AQV_BG_ISA
}  // namespace baseline

using BlocksFn = bool (*)(const BackgroundConstants&, float*, const std::uint8_t*, std::uint8_t*, std::size_t);

struct BlocksImpl {
  BlocksFn fn;
  int lanes;
};

BlocksImpl pick_blocks() {
#if defined(AQV_BG_X86)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512dq") &&
      __builtin_cpu_supports("avx512bw"))
    return {avx512::run_blocks, avx512::kLanes};
  if (__builtin_cpu_supports("avx2")) return {avx2::run_blocks, avx2::kLanes};
#endif
  return {baseline::run_blocks, baseline::kLanes};
}

const BlocksImpl& blocks_impl() {
  static const BlocksImpl impl = pick_blocks();
  return impl;
}

// The reference's own code for pixels [i0, i1) of the flat index, on the block layout (plane stride L
// within a block); in/out are the frame's samples and mask bytes from pixel i0 on.
void run_scalar(const BackgroundConstants& k, float* blocks, int lanes, std::size_t i0, std::size_t i1,
                const std::uint8_t* in, std::uint8_t* out) {
  const int C = k.channels, K = k.components;
  const std::size_t L = std::size_t(lanes), P = std::size_t(K * (2 + C));
  const bool gmm = k.method == AQV_BG_METHOD_GMM;
  float x[3];
  for (std::size_t i = i0; i < i1; ++i) {
    float* const w = blocks + i / L * P * L + i % L;
    for (int c = 0; c < C; ++c) x[c] = float(in[(i - i0) * std::size_t(C) + std::size_t(c)]);
    const bool fg = gmm ? reference::gmm_pixel(w, w + std::size_t(K) * L, w + std::size_t(2 * K) * L, L, x, k)
                        : reference::gbm_pixel(w, w + std::size_t(K) * L, w + std::size_t(2 * K) * L, L, x, k);
    out[i - i0] = fg ? 255 : 0;
  }
}

// Which reference plane block plane p is, and where that plane starts in `s`.
template <class State>
auto plane_of(State& s, int p) {
  const std::size_t n = s.pixels();
  const int K = s.components;
  if (p < K) return s.weight.data() + std::size_t(p) * n;
  if (p < 2 * K) return s.variance.data() + std::size_t(p - K) * n;
  return s.mean.data() + std::size_t(p - 2 * K) * n;
}

}  // namespace

void BackgroundRunner::AlignedDelete::operator()(float* p) const { ::operator delete[](p, std::align_val_t(64)); }

// The reference's initial model (reference::make_background_state) built in place: weights and means 0,
// variances var0. The spec was checked (BackgroundModel::check).
BackgroundRunner::BackgroundRunner(const BackgroundParams& params, const ImageDesc& frame, Arena& arena)
    : params_(params), lanes_(blocks_impl().lanes), arena_(arena) {
  shape_.width = frame.width;
  shape_.height = frame.height;
  shape_.channels = frame.channels;
  shape_.components = params.method == BackgroundMethod::gmm ? params.components : 1;
  const float var0 = reference::background_constants(params, frame.channels, 1).var0;
  const int K = shape_.components, P = K * (2 + shape_.channels);
  const std::size_t L = std::size_t(lanes_), blocks = (shape_.pixels() + L - 1) / L;
  const std::size_t bytes = blocks * std::size_t(P) * L * sizeof(float);
  blocks_.reset(static_cast<float*>(::operator new[](bytes, std::align_val_t(64))));
  float* st = blocks_.get();
  for (std::size_t b = 0; b < blocks; ++b)
    for (int p = 0; p < P; ++p, st += L) std::fill_n(st, L, p >= K && p < 2 * K ? var0 : 0.0f);
}

// The rate was checked by BackgroundModel::set_learning_rate (host/src/ops/background_model.cpp).
void BackgroundRunner::set_learning_rate(float rate) { params_.learning_rate = rate; }

void BackgroundRunner::read_state(reference::BackgroundState& state) const {
  state = shape_;
  reference::shape_background_state(state, ImageDesc{shape_.width, shape_.height, shape_.channels, PixelFormat::u8},
                                    shape_.components, shape_.frames);
  const std::size_t n = shape_.pixels(), L = std::size_t(lanes_);
  const int P = shape_.components * (2 + shape_.channels);
  for (int p = 0; p < P; ++p) {
    float* const plane = plane_of(state, p);
    for (std::size_t i0 = 0; i0 < n; i0 += L)
      std::memcpy(plane + i0, blocks_.get() + (i0 / L * std::size_t(P) + std::size_t(p)) * L,
                  std::min(L, n - i0) * sizeof(float));
  }
}

// The state's fit was checked by BackgroundModel::write_state.
void BackgroundRunner::write_state(const reference::BackgroundState& state) {
  shape_.frames = state.frames;
  const std::size_t n = shape_.pixels(), L = std::size_t(lanes_);
  const int P = shape_.components * (2 + shape_.channels);
  for (int p = 0; p < P; ++p) {
    const float* const plane = plane_of(state, p);
    for (std::size_t i0 = 0; i0 < n; i0 += L)
      std::memcpy(blocks_.get() + (i0 / L * std::size_t(P) + std::size_t(p)) * L, plane + i0,
                  std::min(L, n - i0) * sizeof(float));
  }
}

void BackgroundRunner::run(ConstImageView frame, ImageView mask) {
  const int C = shape_.channels;
  const BackgroundConstants k = reference::background_constants(params_, C, shape_.frames + 1);
  const std::size_t n = shape_.pixels(), width = std::size_t(shape_.width), height = std::size_t(shape_.height);
  const std::size_t row = width * std::size_t(C);
  const std::uint8_t* in = frame.data;
  std::uint8_t* out = mask.data;
  // The blocks run along the flat index: rows of a padded view are packed first.
  const bool packed_in = frame.stride_bytes != row, packed_out = mask.stride_bytes != width;
  if (packed_in) {
    packed_in_.resize(n * std::size_t(C));
    for (std::size_t y = 0; y < height; ++y) std::memcpy(packed_in_.data() + y * row, frame.row(int(y)), row);
    in = packed_in_.data();
  }
  if (packed_out) {
    packed_out_.resize(n);
    out = packed_out_.data();
  }
  const BlocksImpl& impl = blocks_impl();
  const std::size_t L = std::size_t(lanes_), P = std::size_t(shape_.components * (2 + C));
  const std::size_t full = n / L;  // whole blocks; the pixels after them run the reference's scalar code
  float* const st = blocks_.get();
  // 4096 pixels a task (~10-30 us): the 160x120 mask of the pipeline is 5 tasks, so a worker that wakes
  // late still finds work, and a worker that never wakes costs nothing.
  const std::size_t blocks_per_task = 4096 / L;
  const int tasks = int(std::max<std::size_t>(1, (full + blocks_per_task - 1) / blocks_per_task));
  run_tasks(arena_, tasks, [&](int task) {
    const std::size_t b0 = std::size_t(task) * blocks_per_task, b1 = std::min(full, b0 + blocks_per_task);
    const std::size_t i0 = b0 * L;
    std::size_t done = b0;
    if (b1 > b0 && impl.fn(k, st + b0 * P * L, in + i0 * std::size_t(C), out + i0, b1 - b0)) done = b1;
    const std::size_t i1 = task == tasks - 1 ? n : b1 * L;
    run_scalar(k, st, lanes_, done * L, i1, in + done * L * std::size_t(C), out + done * L);
  });
  if (packed_out)
    for (std::size_t y = 0; y < height; ++y) std::memcpy(mask.row(int(y)), packed_out_.data() + y * width, width);
  if (k.alpha > 0.0f) ++shape_.frames;
}

namespace {

class CpuBackgroundModel final : public BackgroundModel {
 public:
  CpuBackgroundModel(CpuDevice& device, const Spec& spec)
      : BackgroundModel(spec), runner_(spec.params, spec.frame, device.arena()) {}
  void enqueue_read_state(Stream&, reference::BackgroundState& state) override { runner_.read_state(state); }
  long long frames_learned() const override { return runner_.frames(); }
  void restart_learning() override { runner_.restart_learning(); }

 protected:
  void record(Stream&, const DeviceImage& frame, DeviceImage& mask) override {
    runner_.run(as_cpu(frame).pixels.view(), as_cpu(mask).pixels.view());
  }
  void record_write_state(Stream&, const reference::BackgroundState& state) override { runner_.write_state(state); }
  void apply_learning_rate(float rate) override { runner_.set_learning_rate(rate); }

 private:
  BackgroundRunner runner_;
};

}  // namespace

std::unique_ptr<BackgroundModel> make(CpuDevice& device, const BackgroundModel::Spec& spec) {
  return std::make_unique<CpuBackgroundModel>(device, spec);
}

}  // namespace aquavis::cpu
