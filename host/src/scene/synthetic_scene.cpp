#include "aquavis/synthetic_scene.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "aquavis/error.hpp"
#include "fish_wander.hpp"

namespace aquavis {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::uint32_t hash(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  std::uint32_t h = x * 0x8da6b343u ^ y * 0xd8163841u ^ z * 0xcb1ab31fu;
  h ^= h >> 15;
  h *= 0x2c1b3c6du;
  h ^= h >> 12;
  h *= 0x297a2d39u;
  h ^= h >> 15;
  return h;
}
double unit(std::uint32_t h) { return double(h) / 4294967296.0; }

// Smooth value noise in [0, 1) on a grid of `cell` pixels.
double value_noise(double x, double y, double cell, std::uint32_t seed) {
  const double gx = x / cell, gy = y / cell;
  const auto ix = std::uint32_t(int(std::floor(gx)) + 4096), iy = std::uint32_t(int(std::floor(gy)) + 4096);
  const double fx = gx - std::floor(gx), fy = gy - std::floor(gy);
  const double sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
  const double a = unit(hash(ix, iy, seed)), b = unit(hash(ix + 1, iy, seed));
  const double c = unit(hash(ix, iy + 1, seed)), d = unit(hash(ix + 1, iy + 1, seed));
  return (a + (b - a) * sx) * (1 - sy) + (c + (d - c) * sx) * sy;
}

}  // namespace

SyntheticScene::SyntheticScene(const SyntheticSceneParams& p) : params_(p) {
  if (p.width < 16 || p.height < 16 || p.frames < 1 || !(p.fps > 0))
    throw Error(ErrorKind::invalid_argument, "synthetic scene needs at least 16x16 pixels, one frame and fps > 0");
  if (!(p.speed > 0) || !std::isfinite(p.speed))
    throw Error(ErrorKind::invalid_argument, "synthetic scene: the fish's speed must be a finite number > 0");
  if (p.path == FishPath::wander) {
    // Integrated once for the scene's frames; a frame past them walks the path again from time 0.
    scene::FishWander walk(p.seed, p.width, p.height);
    wander_.reserve(static_cast<std::size_t>(p.frames));
    for (int i = 0; i < p.frames; ++i) {
      const scene::FishPosition at = walk.at(i * p.speed / p.fps);
      wander_.push_back(sized_fish(at.cx, at.cy));
    }
  }
}

// Nearer (lower) looks bigger.
SyntheticScene::Fish SyntheticScene::sized_fish(double cx, double cy) const {
  const double scale = params_.width / 320.0 * (0.9 + 0.25 * (cy / params_.height));
  return {cx, cy, 15.0 * scale, 7.0 * scale};
}

SyntheticScene::Fish SyntheticScene::wander_fish(int index) const {
  if (index < 0) throw Error(ErrorKind::invalid_argument, "synthetic scene: frame index " + std::to_string(index) + " is negative");
  if (index < int(wander_.size())) return wander_[static_cast<std::size_t>(index)];
  const scene::FishPosition at = scene::FishWander(params_.seed, params_.width, params_.height).at(index * params_.speed / params_.fps);
  return sized_fish(at.cx, at.cy);
}

SyntheticScene::Fish SyntheticScene::fish(int index) const {
  if (params_.path == FishPath::wander) return wander_fish(index);
  const double W = params_.width, H = params_.height, t = index * params_.speed / params_.fps;
  // A slow figure-of-eight across the upper and middle water, a little faster than the robot can turn.
  const double cx = W * (0.5 + 0.36 * std::sin(2 * kPi * t / 9.0 + 0.3));
  const double cy = H * (0.42 + 0.18 * std::sin(4 * kPi * t / 9.0));
  const double scale = W / 320.0 * (0.9 + 0.25 * (cy / H));  // nearer (lower) looks bigger
  return {cx, cy, 15.0 * scale, 7.0 * scale};
}

Box SyntheticScene::target_box(int index) const {
  const Fish f = fish(index);
  const double x0 = std::max(0.0, f.cx - f.rx), y0 = std::max(0.0, f.cy - f.ry);
  const double x1 = std::min(double(params_.width), f.cx + f.rx), y1 = std::min(double(params_.height), f.cy + f.ry);
  return {x0, y0, std::max(0.0, x1 - x0), std::max(0.0, y1 - y0)};
}

HostImage SyntheticScene::frame(int index) const {
  const int W = params_.width, H = params_.height;
  const double t = index / params_.fps, s = W / 320.0;
  const std::uint32_t seed = params_.seed;
  HostImage img(ImageDesc{W, H, 3, PixelFormat::u8});
  const Fish f = fish(index);
  // Water: attenuation per metre and veiling light, in B, G, R. Red is absorbed fastest.
  const double beta[3] = {0.06, 0.09, 0.42};
  const double veil[3] = {170.0, 135.0, 35.0};
  const double horizon = 0.38 * H;  // seabed starts here
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      double rgb[3];  // scene radiance, B, G, R
      double dist;
      if (y < horizon) {  // open water: distance grows towards the top
        dist = 14.0 + 6.0 * (1.0 - y / horizon);
        rgb[0] = rgb[1] = rgb[2] = 0.0;
      } else {  // sand with rocks; caustics flicker on it
        const double depth = (y - horizon) / (H - horizon);
        dist = 1.5 + 11.0 * std::pow(1.0 - depth, 1.6);
        const double sand = 0.55 + 0.35 * value_noise(x, y, 9.0 * s, seed) + 0.1 * value_noise(x, y, 2.5 * s, seed + 1);
        const double rock = value_noise(x, y * 1.6, 38.0 * s, seed + 2) > 0.72 ? 0.45 : 1.0;
        const double caustic = std::pow(std::max(0.0, std::sin(x / (7.0 * s) + 2.1 * t) + std::sin((x + 1.7 * y) / (11.0 * s) - 1.4 * t) +
                                                          std::sin(y / (6.0 * s) + 0.9 * t + 1.0)), 2.0);
        const double light = 1.0 + 0.12 * caustic * (0.75 + 0.25 * std::sin(2 * kPi * 1.3 * t));
        rgb[0] = 150 * sand * rock * light;
        rgb[1] = 175 * sand * rock * light;
        rgb[2] = 205 * sand * rock * light;
      }
      // Plants: five strands rooted on the seabed, swaying with the surge.
      for (int k = 0; k < 5; ++k) {
        const double root = W * (0.1 + 0.2 * k) + 9 * s * std::sin(k * 1.7);
        const double top = H * (0.45 + 0.06 * (k % 3));
        if (y < top) continue;
        const double up = (H - y) / (H - top);
        const double sway = 10 * s * up * up * std::sin(2 * kPi * t / (2.6 + 0.4 * k) + k);
        if (std::abs(x - root - sway) < 2.2 * s * (1.0 - 0.5 * up)) {
          rgb[0] = 40; rgb[1] = 120; rgb[2] = 60;
          dist = std::min(dist, 3.0 + k);
        }
      }
      // The target: an orange fish with a darker tail stripe.
      const double ex = (x + 0.5 - f.cx) / f.rx, ey = (y + 0.5 - f.cy) / f.ry;
      if (ex * ex + ey * ey <= 1.0) {
        const double stripe = std::abs(ex + 0.4) < 0.12 ? 0.5 : 1.0;
        rgb[0] = 50 * stripe; rgb[1] = 130 * stripe; rgb[2] = 245 * stripe;
        dist = 4.0 + 5.0 * (1.0 - f.cy / H);
      }
      std::uint8_t* px = img.bytes.data() + (std::size_t(y) * W + x) * 3;
      for (int c = 0; c < 3; ++c) {
        const double tr = std::exp(-beta[c] * dist);
        const double noise = (unit(hash(std::uint32_t(x), std::uint32_t(y), std::uint32_t(index) * 3u + std::uint32_t(c) + seed * 977u)) - 0.5) * 6.0;
        px[c] = std::uint8_t(std::clamp(std::lround(rgb[c] * tr + veil[c] * (1 - tr) + noise), 0L, 255L));
      }
    }
  return img;
}

}  // namespace aquavis
