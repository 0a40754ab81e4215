// Area-mean downscaling on the CPU backend: reference::downscale_area's integers, in row loops.
#pragma once
#include <cstdint>
#include <vector>

#include "aquavis/image.hpp"

namespace aquavis::cpu {

class DownscaleRunner {
 public:
  DownscaleRunner(const ImageDesc& input, int factor);
  void run(ConstImageView src, ImageView dst);
  const ImageDesc& input_desc() const { return input_; }
  const ImageDesc& output_desc() const { return output_; }

 private:
  ImageDesc input_, output_;
  int factor_;
  std::vector<std::uint32_t> column_sums_;  // one output row's block columns summed over the f rows
};

}  // namespace aquavis::cpu
