// MSRCR on the CPU backend: the reference's arithmetic, reorganised to vectorise and use all cores.
#pragma once
#include <cstdint>
#include <vector>

#include "aquavis/image.hpp"
#include "aquavis/reference/msrcr.hpp"

namespace aquavis::cpu {

class MsrcrRunner {
 public:
  explicit MsrcrRunner(reference::MsrcrPlan plan);
  void run(ConstImageView input, ImageView output);
  const reference::MsrcrPlan& plan() const { return plan_; }
  // Intermediates of the last run, in the reference's layouts.
  const std::vector<float>& blurred() const { return blurred_; }
  const std::vector<float>& retinex() const { return retinex_; }
  const std::vector<std::uint32_t>& bounds() const { return bounds_; }

 private:
  void load_levels(ConstImageView input);
  void blur_planes();
  void combine();
  void write_output(ImageView output);

  reference::MsrcrPlan plan_;
  std::vector<std::uint16_t> levels_;  // I = pixel + 1, [c][y][x]
  std::vector<float> blurred_;         // [c][s][y][x]
  std::vector<float> retinex_;         // [c][y][x]
  std::vector<std::uint16_t> sum_levels_;  // sum over channels of I (colour restoration)
  std::vector<std::uint32_t> bins_;    // balance bin of each retinex value
  std::vector<std::uint32_t> partial_histograms_;  // per thread [t][c][bin]; merged into t = 0
  std::vector<std::uint32_t> bounds_;  // [c][lo, hi]
};

}  // namespace aquavis::cpu
