// The background models on the CPU backend: bit for bit reference::background_pixel (gmm_pixel /
// gbm_pixel, then gmm_shadow / gbm_shadow when shadows are on; reference/include/aquavis/reference/
// background_pixel.hpp), on a CPU-private layout of the reference's state; read_state / write_state
// convert to and from the reference's planes.
//
// Design: the branch-free structure of kernels/opencl/background.cl in GCC vector extensions
// (cpu_background_blocks.inc). A block of L adjacent pixels of the flat index i = y*w + x is one vector
// per plane (lane l = pixel i + l), and its K*(2+C) plane vectors are contiguous: the state is the
// reference's planes cut into blocks (plane stride L within a block), one memory stream instead of 20
// (colour K = 4), so a plane's vector is one cache line at L = 16 and no two planes fight for a cache
// set. The hit is a -1/0 mask per component that moves with its component through the insertion sort;
// every branch of the reference is a per-lane select. Specialised on K (3..5), C (1, 3) and whether the
// frame learns. Three builds, picked once at run time: AVX-512 F/VL/DQ/BW with 16 lanes (512-bit
// vectors), AVX2 with 8, the baseline (SSE2 / any GCC target) with 4; each includes the kernels inside
// its own `#pragma GCC target` region (see the .inc). The pixels after the last whole block run the
// reference's own scalar code on the block layout (its planes at stride L). Threads: TBB tasks
// (cpu_threads.hpp) of 4096 pixels, whole blocks each; a view with padded rows is packed first.
// Shadows (BackgroundParams::shadows) are a further specialisation of the blocks, a function of its own
// per build (run_blocks<true>) picked once a frame from the frame's constants: the shadow lanes run
// after a block's update, on its model in registers, only in blocks with a foreground lane; off, the
// blocks are the code they were before shadows (objdump of run_blocks<false>, all three builds: the
// same instructions as before shadows, two registers renamed in the AVX ones).
//
// Why colour was slow (K = 4, 640x480, one thread: grey 0.9 ms, colour 4.0 ms, not ~1.7x grey; two
// threads halved both, so compute, not memory): ~1000 instructions per 8-pixel block -- the 20 planes x
// 2 grouped blocks' pointers and 40 state vectors spilled (32 registers), the 3-channel deinterleave and
// the mask store done lane by lane (vpinsrd / vpextrd, 8 byte stores), the hit's variance and means
// updated in every component, and the insertion sort run in every block (colour had no early exit). 16
// lanes had been scalarised (44-62 ms): GCC 12 types a vector comparison by the target of the function
// it is written in, and the always-inlined templates were written outside any target.
// Measurements that chose this (this 2-core AMD EPYC VM, AVX-512; K = 4, one thread, ms per frame,
// medians of one interleaved run per size; the middle rows by a stand-alone copy of the kernels):
//                                                   640x480 grey  colour   320x240 grey  colour
//   previous (8 lanes AVX-512VL, reference planes)          0.99    4.16           0.22    1.02
//   blocks, 8 lanes, the hit updated once                   1.35    2.22           0.33    0.43
//     + the sort skipped when no lane is out of order       0.78    1.21           0.19    0.28
//     + the state prefetched 256 pixels ahead               0.76    1.17           0.18    0.27
//   16 lanes, sort always                                   0.80    1.87           0.18    0.25
//     + the sort skipped                                    0.55    1.41           0.11    0.16
//       (with the old lane-by-lane sample gather)              -    1.82              -    0.28
//     + the state prefetched                                0.47    0.77           0.11    0.18
//     + first-component blocks with constant masks          0.34    0.76           0.08    0.15
// The sort skip: 99% of the blocks have no lane to sort once the model has settled. The prefetch: the
// hardware prefetcher alone keeps too few lines in flight at 640x480 (every second line only: 1.7 ms,
// into L2 only: 0.95, 512 pixels ahead: 0.93; the samples and mask too: no change). The first-component
// path (94% of colour blocks, 97% grey): 30% less time in cache (128x64 colour 0.017 -> 0.012 ms);
// 640x480 colour stays at ~0.75 ms on one thread, which is then memory-bound (24.6 MB read a frame).
// Tried and dropped: masked stores of only the lanes that changed (0.74 -> 0.80 ms colour).
// The other builds, forced on this machine (640x480, one thread, previous -> this): AVX2 colour 4.8 ->
// 0.73 ms, grey 0.95 -> 0.39; baseline (4 lanes, SSE2) colour 13.8 -> 1.5, grey 2.3 -> 0.87.
// bench --stages gmm, 2 threads, K = 4, medians, previous -> this in two consecutive runs (load ~3 on the
// 2 cores), x: against OpenCV in the same run (bgsegm MOG / ours for grey, MOG2 / ours for colour):
//   640x480 grey 0.87 -> 0.32 ms (4.1x -> 11.2x MOG); colour 3.10 -> 0.69 ms (1.1x -> 4.9x MOG2, 3.4 ms)
//   320x240 grey 0.21 -> 0.11 ms (4.4x -> 7.8x MOG);  colour 0.68 -> 0.13 ms (2.0x -> 6.3x MOG2, 0.8 ms)
// When the second core is free, two threads halve the one-thread times (640x480 colour ~0.35 ms); when
// other work holds it, the medians approach the one-thread times.
#include "cpu_background.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <new>
#include <utility>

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
  BlocksFn shadow_fn;  // the same with shadows on
};

BlocksImpl pick_blocks() {
#if defined(AQV_BG_X86)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512dq") &&
      __builtin_cpu_supports("avx512bw"))
    return {avx512::run_blocks<false>, avx512::kLanes, avx512::run_blocks<true>};
  if (__builtin_cpu_supports("avx2")) return {avx2::run_blocks<false>, avx2::kLanes, avx2::run_blocks<true>};
#endif
  return {baseline::run_blocks<false>, baseline::kLanes, baseline::run_blocks<true>};
}

const BlocksImpl& blocks_impl() {
  static const BlocksImpl impl = pick_blocks();
  return impl;
}

// The reference's own code (reference::background_pixel, shadows included) for pixels [i0, i1) of the
// flat index, on the block layout (plane stride L within a block); in/out are the frame's samples and
// mask bytes from pixel i0 on.
void run_scalar(const BackgroundConstants& k, float* blocks, int lanes, std::size_t i0, std::size_t i1,
                const std::uint8_t* in, std::uint8_t* out) {
  const int C = k.channels, K = k.components;
  const std::size_t L = std::size_t(lanes), P = std::size_t(K * (2 + C));
  float x[3];
  for (std::size_t i = i0; i < i1; ++i) {
    float* const w = blocks + i / L * P * L + i % L;
    for (int c = 0; c < C; ++c) x[c] = float(in[(i - i0) * std::size_t(C) + std::size_t(c)]);
    out[i - i0] = reference::background_pixel(w, w + std::size_t(K) * L, w + std::size_t(2 * K) * L, L, x, k);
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
BackgroundRunner::BackgroundRunner(const BackgroundParams& params, const ImageDesc& frame, Arena& arena, MemoryBudget& memory)
    : params_(params), lanes_(blocks_impl().lanes), arena_(arena) {
  shape_.width = frame.width;
  shape_.height = frame.height;
  shape_.channels = frame.channels;
  shape_.components = params.method == BackgroundMethod::gmm ? params.components : 1;
  const float var0 = reference::background_constants(params, frame.channels, 1).var0;
  const int K = shape_.components, P = K * (2 + shape_.channels);
  const std::size_t L = std::size_t(lanes_), blocks = (shape_.pixels() + L - 1) / L;
  const std::size_t bytes = blocks * std::size_t(P) * L * sizeof(float);
  memory_ = memory.reserve(bytes, "the background model of a " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                                      " frame (" + std::to_string(P) + " planes)");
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
  const BlocksFn blocks_fn = k.shadows ? impl.shadow_fn : impl.fn;  // picked once a frame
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
    if (b1 > b0 && blocks_fn(k, st + b0 * P * L, in + i0 * std::size_t(C), out + i0, b1 - b0)) done = b1;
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
      : BackgroundModel(spec), runner_(spec.params, spec.frame, device.arena(), device.memory()) {}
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
