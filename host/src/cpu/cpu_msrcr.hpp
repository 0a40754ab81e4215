// MSRCR on the CPU backend: the reference's arithmetic, reorganised to vectorise and use all cores.
#pragma once
#include <array>
#include <atomic>
#include <cstdint>
#include <vector>

#include "aquavis/image.hpp"
#include "aquavis/reference/msrcr.hpp"
#include "cpu_work_team.hpp"

namespace aquavis::cpu {

class MsrcrRunner {
 public:
  explicit MsrcrRunner(reference::MsrcrPlan plan, WorkTeam& team = WorkTeam::shared());
  void run(ConstImageView input, ImageView output);
  const reference::MsrcrPlan& plan() const { return plan_; }
  // Intermediates of the last run, in the reference's layouts.
  const std::vector<float>& blurred() const { return blurred_; }
  const std::vector<float>& retinex() const { return retinex_; }
  const std::vector<std::uint32_t>& bounds() const { return bounds_; }

 private:
  // Everything one participant of the team writes to, allocated once: per-frame allocations were
  // ~20% of the 320x240 frame (page faults and zeroing of 300 KB blur buffers and 1.5 MB histograms).
  struct Scratch {
    std::vector<float> a, b, sum;           // blur ping-pong planes, running column sums
    std::vector<float> ln_level;            // ln I of one combine chunk
    std::vector<std::uint16_t> sum_levels;  // sum over channels of I, one combine chunk
    std::vector<std::uint32_t> histogram;   // [c][bin], zero outside [lowest, highest]
    std::array<std::uint32_t, 3> lowest{}, highest{};  // bins this participant touched this frame
  };

  void blur_plane(ConstImageView input, int plane, Scratch& scratch);
  void combine_chunk(int channel, int chunk, Scratch& scratch);
  void merge_histograms();
  void write_rows(ImageView output, int first_row, int end_row);
  int combine_chunks() const;

  reference::MsrcrPlan plan_;
  WorkTeam& team_;
  std::vector<Scratch> scratch_;       // one per participant
  std::vector<std::uint16_t> levels_;  // I = pixel + 1, [c][y][x]
  std::vector<float> blurred_;         // [c][s][y][x]
  std::vector<float> retinex_;         // [c][y][x]
  std::vector<std::uint16_t> bins_;    // balance bin of each retinex value (< 2^16)
  std::vector<std::uint32_t> merged_;  // [c][bin], valid inside [lowest, highest] of the channel
  std::vector<std::uint8_t> level_of_bin_;  // [c][bin - lo]: reference::balance_level for bins lo..hi
  std::vector<std::uint32_t> bounds_;  // [c][lo, hi]
  std::array<std::atomic<int>, 3> planes_done_{};  // blurred planes finished, per channel
  std::atomic<int> levels_done_{0};                // channels whose levels_ are written
};

}  // namespace aquavis::cpu
