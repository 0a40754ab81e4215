// MSRCR on the CPU backend: the reference's arithmetic, reorganised to vectorise and use all cores.
#pragma once
#include <array>
#include <atomic>
#include <cstdint>
#include <vector>

#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/task_group.h>

#include "aquavis/image.hpp"
#include "aquavis/reference/msrcr.hpp"
#include "cpu_memory.hpp"
#include "cpu_threads.hpp"

namespace aquavis::cpu {

class MsrcrRunner {
 public:
  // Reserves its buffers (and every thread's scratch) against `memory` before allocating them.
  MsrcrRunner(reference::MsrcrPlan plan, Arena& arena, MemoryBudget& memory);
  void run(ConstImageView input, ImageView output);
  const reference::MsrcrPlan& plan() const { return plan_; }
  // Intermediates of the last run, in the reference's layouts.
  const std::vector<float>& blurred() const { return blurred_; }
  const std::vector<float>& retinex() const { return retinex_; }
  const std::vector<std::uint32_t>& bounds() const { return bounds_; }

 private:
  // Everything one thread writes to, allocated on its first task and kept: per-frame allocations were
  // ~20% of the 320x240 frame (page faults and zeroing of 300 KB blur buffers and 1.5 MB histograms).
  // A thread runs one of this runner's tasks at a time (no task waits inside), so no locks.
  struct Scratch {
    std::vector<float> a, b, sum;           // blur ping-pong planes, running column sums
    std::vector<float> ln_level;            // ln I of one combine chunk
    std::vector<std::uint16_t> sum_levels;  // sum over channels of I, one combine chunk
    std::vector<std::uint32_t> histogram;   // [c][bin], zero outside [lowest, highest]
    std::array<std::uint32_t, 3> lowest{}, highest{};  // bins this thread touched this frame
  };

  Scratch make_scratch() const;
  void blur_plane(ConstImageView input, int plane, tbb::task_group& group);
  // One of channel c's inputs is ready (a blurred plane, or a channel's levels); after the last, its
  // combine chunks are spawned.
  void input_ready(int channel, tbb::task_group& group);
  void combine_chunk(int channel, int chunk, Scratch& scratch);
  void merge_histograms();
  void write_rows(ImageView output, int first_row, int end_row);
  int combine_chunks() const;

  reference::MsrcrPlan plan_;
  Arena& arena_;
  Reservation memory_;
  tbb::enumerable_thread_specific<Scratch> scratch_;
  std::vector<std::uint16_t> levels_;  // I = pixel + 1, [c][y][x]
  std::vector<float> blurred_;         // [c][s][y][x]
  std::vector<float> retinex_;         // [c][y][x]
  std::vector<std::uint16_t> bins_;    // balance bin of each retinex value (< 2^16)
  std::vector<std::uint32_t> merged_;  // [c][bin], valid inside [lowest, highest] of the channel
  std::vector<std::uint8_t> level_of_bin_;  // [c][bin - lo]: reference::balance_level for bins lo..hi
  std::vector<std::uint32_t> bounds_;  // [c][lo, hi]
  std::array<std::atomic<int>, 3> inputs_pending_{};  // per channel: planes and levels still to come
};

}  // namespace aquavis::cpu
