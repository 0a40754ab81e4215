// The synthetic benchmark frame. Geometry is in normalised coordinates, so every size shows the same scene.
#include "synthetic_frame.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include "aquavis/error.hpp"

namespace aquavis::bench {
namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Uniform in [0, 1) from 53 hash bits.
double unit(std::uint64_t h) { return double(h >> 11) * 0x1.0p-53; }

struct Blob {
  double x, y, radius;  // normalised centre and radius
  double b, g, r;       // added level at the centre
};

std::array<Blob, 6> make_blobs(std::uint64_t seed) {
  std::array<Blob, 6> blobs{};
  std::uint64_t s = splitmix64(seed);
  auto next = [&] { s = splitmix64(s); return unit(s); };
  for (auto& blob : blobs) {
    blob.x = 0.1 + 0.8 * next();
    blob.y = 0.1 + 0.8 * next();
    blob.radius = 0.05 + 0.15 * next();
    const double sign = next() < 0.5 ? -1.0 : 1.0;  // dark rocks or bright objects
    const double level = 30.0 + 50.0 * next();
    blob.b = sign * level * 0.6;
    blob.g = sign * level * 0.8;
    blob.r = sign * level * 1.0;
  }
  return blobs;
}

}  // namespace

HostImage make_synthetic_frame(int width, int height, std::uint64_t seed) {
  if (width < 1 || height < 1)
    throw Error(ErrorKind::invalid_argument,
                "synthetic frame: size must be positive, got " + std::to_string(width) + "x" + std::to_string(height));
  HostImage image(ImageDesc{width, height, 3, PixelFormat::u8});
  const auto blobs = make_blobs(seed);
  const double two_pi = 2.0 * std::numbers::pi;
  for (int y = 0; y < height; ++y) {
    std::uint8_t* row = image.view().row(y);
    const double v = (y + 0.5) / height;
    for (int x = 0; x < width; ++x) {
      const double u = (x + 0.5) / width;
      // Water: brighter towards the surface (top), blue-green, red mostly absorbed.
      double b = 105.0 + 70.0 * (1.0 - v) + 18.0 * std::sin(two_pi * (1.3 * u + 0.4 * v));
      double g = 95.0 + 60.0 * (1.0 - v) + 22.0 * std::cos(two_pi * (0.8 * u - 1.1 * v));
      double r = 22.0 + 28.0 * (1.0 - v) + 6.0 * std::sin(two_pi * (2.1 * u + 1.7 * v));
      for (const auto& blob : blobs) {
        const double dx = (u - blob.x) * width / height, dy = v - blob.y;
        const double w = std::exp(-(dx * dx + dy * dy) / (2.0 * blob.radius * blob.radius));
        b += w * blob.b;
        g += w * blob.g;
        r += w * blob.r * 0.5;
      }
      const std::uint64_t pixel = seed ^ (std::uint64_t(y) << 32) ^ std::uint64_t(x);
      const std::array<double, 3> level{b, g, r};
      for (int c = 0; c < 3; ++c) {
        const double noise = (unit(splitmix64(pixel * 3 + std::uint64_t(c))) - 0.5) * 14.0;  // +-7 levels
        row[3 * x + c] = std::uint8_t(std::clamp(std::lround(level[std::size_t(c)] + noise), 0L, 255L));
      }
    }
  }
  return image;
}

}  // namespace aquavis::bench
