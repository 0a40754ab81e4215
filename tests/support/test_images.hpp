// Synthetic test images with a fixed seed, and padded views of them (OpenCV's randomSubMat idea).
#pragma once
#include <cstdint>
#include <vector>

#include "aquavis/image.hpp"

namespace aquavis::test {

HostImage random_image(int width, int height, int channels, std::uint32_t seed);
// Smooth gradients plus noise: closer to a photograph than uniform noise.
HostImage natural_image(int width, int height, int channels, std::uint32_t seed);

// An image stored with `pad` extra bytes at the end of every row; view() has the padded stride.
struct PaddedImage {
  ImageDesc desc;
  std::size_t stride = 0;
  std::vector<std::uint8_t> bytes;
  ConstImageView view() const { return {bytes.data(), desc, stride}; }
  ImageView view() { return {bytes.data(), desc, stride}; }
};
PaddedImage padded_copy(ConstImageView src, std::size_t pad, std::uint8_t fill);
HostImage tight_copy(ConstImageView src);

double psnr(ConstImageView a, ConstImageView b);
struct LevelDiff {
  int max_abs = 0;
  double share_within_one = 1.0;  // share of samples with |a-b| <= 1
  std::size_t differing = 0;
};
LevelDiff level_diff(ConstImageView a, ConstImageView b);

}  // namespace aquavis::test
