// Semi-global matching on the CPU backend, bit for bit reference::census_transform ..
// reference::select_disparities. The reference walks each of the 8 paths over a whole volume of its
// own; here the paths travel in two sweeps, as Hirschmuller's paper arranges them: the forward sweep
// (rows down, columns right) carries left->right, top->bottom and the two downward diagonals, keeping
// only the previous row's path costs, and the backward sweep the four mirrored paths. Each sweep adds
// into its own sum volume, so the two run at once on two threads, and the selection adds them per row.
// The inner loops run along the disparity axis in 16-bit lanes (cpu_stereo_kernels.inc).
#include <algorithm>
#include <array>
#include <cstring>
#include <vector>

#include "aquavis/ops/stereo_matcher.hpp"
#include "cpu_device.hpp"
#include "cpu_threads.hpp"
#include "stereo_constants.h"

// The AVX-512 / AVX2 builds need GCC's `#pragma GCC target` (as cpu_nn.cpp's); Clang (the fuzz build)
// compiles the baseline only.
#if (defined(__x86_64__) || defined(__i386__)) && defined(__GNUC__) && !defined(__clang__)
#define AQV_SGM_X86 1
#endif

namespace aquavis::cpu {
namespace {

// The pad either side of a stored path-cost vector: large enough never to win the d -+ 1 term, small
// enough that pad + P1 fits 16 bits (0x7fff + AQV_STEREO_MAX_P2 < 0x10000).
constexpr std::uint16_t kPathPad = 0x7fff;

// The disparity axis is padded to whole groups of 32 lanes: the path loop's narrowest type (the u8 costs)
// makes GCC's vector step 32 disparities, and a count such as 16, 48 or 80 ran its last 16 one by one
// (measured on a 450x375 pair: 32.7 / 35.6 / 37.8 ms a pair at 16 / 48 / 80 disparities against 16.2 /
// 15.9 / 20.5 at 32 / 64 / 96). A padding lane's cost is raised by kPadPenalty, so its path costs (>= 0x7000:
// above any real one, at most 62 + P2, and below 0x7000 + 62 + P2 + P2 < 0x10000) are never a minimum and
// never win the d +- 1 term of the last real disparity (the real minimum is at most 62, so m + P2 is
// smaller); their 16-bit sums may wrap and are never read.
constexpr int kLaneGroup = 32;
constexpr std::uint16_t kPadPenalty = 0x7000;

// One row of one sweep for sweep_row (cpu_stereo_kernels.inc): k = 0 is the horizontal path, k >= 1 the
// vertical and diagonal ones, whose previous pixel is (x - qdx[k], y - sy) in the previous row's buffer.
struct RowJob {
  int w, lanes, stride, sx, x_first;
  bool first_row;
  const std::uint8_t* costs;  // this row's [x][lane]
  std::uint16_t* sums;        // this row's [x][lane]
  const std::uint8_t* grey;   // this row
  const std::uint8_t* grey_prev;  // the previous row of the sweep (null on its first)
  const std::uint16_t* rows_prev[4];  // previous row's path costs [x][stride], k >= 1
  std::uint16_t* rows_cur[4];
  const std::uint16_t* mins_prev[4];
  std::uint16_t* mins_cur[4];
  int qdx[4];
  std::uint16_t* horizontal[2];  // two vectors of `stride`, alternating
  const std::uint16_t* zero;     // the zero vector of `stride`, pads kPathPad
  const std::uint16_t* lane_penalty;
  const std::uint16_t* p2_of_step;  // P2 by |intensity step|, 256 entries
  std::uint16_t p1;
};

}  // namespace

#if defined(AQV_SGM_X86)
#pragma GCC push_options
#pragma GCC target("avx512f,avx512bw,avx512vl,avx512vpopcntdq,popcnt")
#define AQV_SGM_NS avx512
#include "cpu_stereo_kernels.inc"
#undef AQV_SGM_NS
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx2,popcnt")
#define AQV_SGM_NS avx2
#include "cpu_stereo_kernels.inc"
#undef AQV_SGM_NS
#pragma GCC pop_options
#endif

#define AQV_SGM_NS baseline
#include "cpu_stereo_kernels.inc"
#undef AQV_SGM_NS

namespace {

struct SgmKernels {
  void (*census_row)(const std::uint8_t* const*, int, std::uint64_t*, std::uint8_t*);
  void (*cost_row)(const std::uint64_t*, const std::uint64_t*, int, int, int, int, std::uint8_t, std::uint8_t*);
  using SweepRow = void (*)(const RowJob&);
  SweepRow sweep_row[2][2];  // [paths == 8][fresh]
  void (*add_rows)(const std::uint16_t*, const std::uint16_t*, std::size_t, std::uint16_t*);
  int (*winner)(const std::uint16_t*, int, int, bool&);
  void (*right_winners)(const std::uint16_t*, int, int, int, int, std::uint16_t*, std::uint16_t*);
};

#define AQV_SGM_KERNELS(ns) \
  SgmKernels {                                                                                                          \
    ns::census_row, ns::cost_row,                                                                                       \
        {{ns::sweep_row<2, false>, ns::sweep_row<2, true>}, {ns::sweep_row<4, false>, ns::sweep_row<4, true>}},       \
        ns::add_rows, ns::winner, ns::right_winners                                                      \
  }

SgmKernels pick_kernels() {
#if defined(AQV_SGM_X86)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") &&
      __builtin_cpu_supports("avx512vpopcntdq") && __builtin_cpu_supports("popcnt"))
    return AQV_SGM_KERNELS(avx512);
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt")) return AQV_SGM_KERNELS(avx2);
#endif
  return AQV_SGM_KERNELS(baseline);
}

const SgmKernels& kernels() {
  static const SgmKernels k = pick_kernels();
  return k;
}

// Two sum volumes let the sweeps run at once; past this many cost cells (128 MiB per volume) the
// backward sweep adds into the forward sweep's volume after it instead, halving the memory. 2^26: at
// 2^25, 640x480 with 128 disparities (39 M cells) ran its sweeps in turn, 0.58x StereoSGBM 3WAY's speed.
constexpr std::size_t kTwoVolumeCells = std::size_t(1) << 26;

class SgmRunner {
 public:
  SgmRunner(int width, int height, const reference::SgmParams& params)
      : w_(width), h_(height), nd_(params.num_disparities), lanes_((params.num_disparities + kLaneGroup - 1) / kLaneGroup * kLaneGroup),
        p_(params) {
    const std::size_t cells = std::size_t(w_) * std::size_t(h_) * std::size_t(lanes_);
    census_[0].resize(std::size_t(w_) * std::size_t(h_));
    census_[1].resize(std::size_t(w_) * std::size_t(h_));
    costs_.resize(cells);
    sums_[0].resize(cells);
    if (cells <= kTwoVolumeCells) sums_[1].resize(cells);
    for (int step = 0; step < 256; ++step)
      p2_of_step_[std::size_t(step)] = std::uint16_t(
          p_.p2_gradient > 0 ? std::max(p_.p1, p_.p2 * p_.p2_gradient / (p_.p2_gradient + step)) : p_.p2);
    lane_penalty_.assign(std::size_t(lanes_), 0);
    std::fill(lane_penalty_.begin() + nd_, lane_penalty_.end(), kPadPenalty);
  }

  void run(Arena& arena, ConstImageView left, ConstImageView right, ImageView disparity) {
    const SgmKernels& k = kernels();
    run_tasks(arena, 2, [&](int side) { census(k, side == 0 ? left : right, census_[side].data()); });
    const int cost_tasks = std::min(h_, 4 * arena.threads());
    run_tasks(arena, cost_tasks, [&](int task) {
      std::vector<std::uint64_t> reversed(static_cast<std::size_t>(w_));
      for (int y = h_ * task / cost_tasks; y < h_ * (task + 1) / cost_tasks; ++y) {
        const std::uint64_t* right_row = &census_[1][std::size_t(y) * std::size_t(w_)];
        std::reverse_copy(right_row, right_row + w_, reversed.begin());
        k.cost_row(&census_[0][std::size_t(y) * std::size_t(w_)], reversed.data(), w_, p_.min_disparity, nd_, lanes_,
                   std::uint8_t(p_.outside_cost), &costs_[cell(0, y)]);
      }
    });
    const bool two_volumes = !sums_[1].empty();
    if (two_volumes) {
      run_tasks(arena, 2, [&](int task) { sweep(k, left, task == 0, sums_[task].data(), true); });
    } else {
      sweep(k, left, true, sums_[0].data(), true);
      sweep(k, left, false, sums_[0].data(), false);
    }
    const int select_tasks = std::min(h_, 4 * arena.threads());
    run_tasks(arena, select_tasks, [&](int task) {
      SelectScratch scratch(w_, lanes_);
      for (int y = h_ * task / select_tasks; y < h_ * (task + 1) / select_tasks; ++y) select_row(k, y, two_volumes, scratch, disparity);
    });
  }

 private:
  std::size_t cell(int x, int y) const { return (std::size_t(y) * std::size_t(w_) + std::size_t(x)) * std::size_t(lanes_); }

  void census(const SgmKernels& k, ConstImageView grey, std::uint64_t* out) const {
    // Each row once, padded by replicated edge pixels; the window's rows are then clamped row pointers.
    const int pad = AQV_CENSUS_HALF_WIDTH, rows = 2 * AQV_CENSUS_HALF_HEIGHT + 1, stride = w_ + 2 * pad;
    std::vector<std::uint8_t> padded(std::size_t(h_) * std::size_t(stride));
    for (int y = 0; y < h_; ++y) {
      const std::uint8_t* src = grey.row(y);
      std::uint8_t* dst = &padded[std::size_t(y) * std::size_t(stride)];
      std::memset(dst, src[0], std::size_t(pad));
      std::memcpy(dst + pad, src, std::size_t(w_));
      std::memset(dst + pad + w_, src[w_ - 1], std::size_t(pad));
    }
    const std::uint8_t* row_ptrs[2 * AQV_CENSUS_HALF_HEIGHT + 1];
    std::vector<std::uint8_t> bytes(8 * std::size_t(w_));
    for (int y = 0; y < h_; ++y) {
      for (int i = 0; i < rows; ++i)
        row_ptrs[i] = &padded[std::size_t(std::clamp(y + i - AQV_CENSUS_HALF_HEIGHT, 0, h_ - 1)) * std::size_t(stride)];
      k.census_row(row_ptrs, w_, out + std::size_t(y) * std::size_t(w_), bytes.data());
    }
  }

  // One sweep's four paths (two with paths = 4): `forward` runs rows down and columns right. Path k = 0
  // is horizontal (its previous pixel's costs in one vector), k = 1 vertical, k = 2, 3 the diagonals
  // (sx, sy) and (-sx, sy), each with the previous row's costs in a buffer; an out-of-image neighbour is
  // the zero vector. `fresh`: this sweep writes the sums (else it adds to what is there).
  void sweep(const SgmKernels& k, ConstImageView grey, bool forward, std::uint16_t* sums, bool fresh) const {
    const int sx = forward ? 1 : -1, sy = forward ? 1 : -1, stride = lanes_ + 2;
    const int paths = p_.paths == 8 ? 4 : 2;
    const int qdx[4] = {sx, 0, sx, -sx};  // q = (x - qdx, y - sy) for the paths k >= 1; (x - sx, y) for k = 0
    std::vector<std::uint16_t> rows[2][4], mins[2][4];
    for (int b = 0; b < 2; ++b)
      for (int v = 1; v < paths; ++v) {
        rows[b][v].assign(std::size_t(w_) * std::size_t(stride), kPathPad);
        mins[b][v].assign(std::size_t(w_), 0);
      }
    std::vector<std::uint16_t> zero(std::size_t(stride), 0), horizontal[2];
    zero.front() = zero.back() = kPathPad;
    horizontal[0] = horizontal[1] = zero;
    const SgmKernels::SweepRow row_kernel = k.sweep_row[paths == 4][fresh];
    RowJob job{};
    job.w = w_, job.lanes = lanes_, job.stride = stride, job.sx = sx, job.x_first = forward ? 0 : w_ - 1;
    job.zero = zero.data(), job.lane_penalty = lane_penalty_.data(), job.p2_of_step = p2_of_step_.data();
    job.p1 = std::uint16_t(p_.p1);
    job.horizontal[0] = horizontal[0].data(), job.horizontal[1] = horizontal[1].data();
    for (int v = 0; v < 4; ++v) job.qdx[v] = qdx[v];
    const int y_first = forward ? 0 : h_ - 1;
    for (int n = 0; n < h_; ++n) {
      const int y = y_first + sy * n;
      const int cur = n & 1, before = cur ^ 1;
      job.first_row = n == 0;
      job.costs = &costs_[cell(0, y)];
      job.sums = sums + cell(0, y);
      job.grey = grey.row(y);
      job.grey_prev = n > 0 ? grey.row(y - sy) : nullptr;
      for (int v = 1; v < paths; ++v) {
        job.rows_prev[v] = rows[before][v].data(), job.rows_cur[v] = rows[cur][v].data();
        job.mins_prev[v] = mins[before][v].data(), job.mins_cur[v] = mins[cur][v].data();
      }
      row_kernel(job);
    }
  }


  struct SelectScratch {
    SelectScratch(int w, int nd)
        : sums(static_cast<std::size_t>(w) * static_cast<std::size_t>(nd)), right_cost(static_cast<std::size_t>(w)), right_d(static_cast<std::size_t>(w)) {}
    std::vector<std::uint16_t> sums, right_cost, right_d;
  };

  void select_row(const SgmKernels& k, int y, bool two_volumes, SelectScratch& scratch, ImageView disparity) const {
    const std::size_t n = std::size_t(w_) * std::size_t(lanes_);
    const std::uint16_t* row = &sums_[0][cell(0, y)];
    if (two_volumes) {
      k.add_rows(row, &sums_[1][cell(0, y)], n, scratch.sums.data());
      row = scratch.sums.data();
    }
    const int md = p_.min_disparity;
    if (p_.lr_max_diff >= 0) k.right_winners(row, w_, md, nd_, lanes_, scratch.right_cost.data(), scratch.right_d.data());
    auto* out = reinterpret_cast<std::int16_t*>(disparity.row(y));
    for (int x = 0; x < w_; ++x) {
      const std::uint16_t* s = row + std::size_t(x) * std::size_t(lanes_);
      bool ambiguous = false;
      const int best = k.winner(s, nd_, p_.uniqueness, ambiguous);
      bool valid = !ambiguous;
      if (valid && p_.lr_max_diff >= 0) {
        const int xr = x - (md + best);
        if (xr >= 0 && std::abs(best - int(scratch.right_d[std::size_t(xr)])) > p_.lr_max_diff) valid = false;
      }
      if (!valid) {
        out[x] = AQV_STEREO_INVALID;
        continue;
      }
      int offset = 0;
      if (p_.subpixel && best > 0 && best + 1 < nd_) {
        const int a = s[best - 1], b = s[best + 1];
        const int e = std::max(a + b - 2 * int(s[best]), 1);
        offset = int(unsigned(16 * (a - b) + e + 32 * e) / unsigned(2 * e)) - 16;  // reference::select_disparities
      }
      out[x] = std::int16_t(AQV_STEREO_SUBPIXEL_SCALE * (md + best) + offset);
    }
  }

  int w_, h_, nd_;
  int lanes_;  // nd_ rounded up to kLaneGroup: the stride of the cost and sum volumes and the path loop's count
  std::vector<std::uint16_t> lane_penalty_;  // 0 for the real disparities, kPadPenalty for the padding
  // P2 by |intensity step| (reference::path_costs): a table, since the division per path and pixel was a
  // third of a sweep's time.
  std::array<std::uint16_t, 256> p2_of_step_{};
  reference::SgmParams p_;
  std::vector<std::uint64_t> census_[2];
  std::vector<std::uint8_t> costs_;
  std::vector<std::uint16_t> sums_[2];
};

class CpuStereoMatcher final : public StereoMatcher {
 public:
  CpuStereoMatcher(CpuDevice& device, const Spec& spec) : StereoMatcher(spec), device_(device), runner_(spec.width, spec.height, spec.params) {}

 protected:
  void record(Stream&, const DeviceImage& left, const DeviceImage& right, DeviceImage& disparity) override {
    runner_.run(device_.arena(), as_cpu(left).pixels.view(), as_cpu(right).pixels.view(), as_cpu(disparity).pixels.view());
  }

 private:
  CpuDevice& device_;
  SgmRunner runner_;
};

}  // namespace

std::unique_ptr<StereoMatcher> make(CpuDevice& device, const StereoMatcher::Spec& spec) {
  return std::make_unique<CpuStereoMatcher>(device, spec);
}

}  // namespace aquavis::cpu
