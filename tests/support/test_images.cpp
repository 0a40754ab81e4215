#include "support/test_images.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>

namespace aquavis::test {

HostImage random_image(int width, int height, int channels, std::uint32_t seed) {
  HostImage img(ImageDesc{width, height, channels, PixelFormat::u8});
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> dist(0, 255);
  for (auto& b : img.bytes) b = std::uint8_t(dist(rng));
  return img;
}

HostImage natural_image(int width, int height, int channels, std::uint32_t seed) {
  HostImage img(ImageDesc{width, height, channels, PixelFormat::u8});
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 6.0);
  const double fx = 6.2831853 / std::max(width, 8), fy = 6.2831853 / std::max(height, 8);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < channels; ++c) {
        const double base = 40.0 + 30.0 * c + 50.0 * std::sin(fx * x * (1 + c)) * std::cos(fy * y * 2) +
                            ((x / 16 + y / 16) % 2 ? 25.0 : 0.0);
        const double v = std::clamp(base + noise(rng), 0.0, 255.0);
        img.bytes[(std::size_t(y) * width + x) * channels + c] = std::uint8_t(std::lround(v));
      }
  return img;
}

PaddedImage padded_copy(ConstImageView src, std::size_t pad, std::uint8_t fill) {
  PaddedImage p;
  p.desc = src.desc;
  p.stride = src.desc.row_bytes() + pad;
  p.bytes.assign(p.stride * std::size_t(src.desc.height), fill);
  for (int y = 0; y < src.desc.height; ++y) std::memcpy(p.bytes.data() + p.stride * y, src.row(y), src.desc.row_bytes());
  return p;
}

HostImage tight_copy(ConstImageView src) {
  HostImage img(src.desc);
  for (int y = 0; y < src.desc.height; ++y)
    std::memcpy(img.bytes.data() + img.desc.row_bytes() * y, src.row(y), src.desc.row_bytes());
  return img;
}

static void require_same_shape(ConstImageView a, ConstImageView b) {
  if (!(a.desc == b.desc)) throw std::invalid_argument("images differ in shape: " + to_string(a.desc) + " vs " + to_string(b.desc));
}

double psnr(ConstImageView a, ConstImageView b) {
  require_same_shape(a, b);
  double se = 0;
  for (int y = 0; y < a.desc.height; ++y)
    for (std::size_t i = 0; i < a.desc.row_bytes(); ++i) {
      const double d = double(a.row(y)[i]) - double(b.row(y)[i]);
      se += d * d;
    }
  const double mse = se / double(a.desc.bytes());
  return mse == 0 ? INFINITY : 10.0 * std::log10(255.0 * 255.0 / mse);
}

LevelDiff level_diff(ConstImageView a, ConstImageView b) {
  require_same_shape(a, b);
  LevelDiff d;
  std::size_t within = 0;
  for (int y = 0; y < a.desc.height; ++y)
    for (std::size_t i = 0; i < a.desc.row_bytes(); ++i) {
      const int diff = std::abs(int(a.row(y)[i]) - int(b.row(y)[i]));
      d.max_abs = std::max(d.max_abs, diff);
      within += diff <= 1;
      d.differing += diff != 0;
    }
  d.share_within_one = double(within) / double(a.desc.bytes());
  return d;
}

}  // namespace aquavis::test
