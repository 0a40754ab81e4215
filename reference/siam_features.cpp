#include "aquavis/reference/siam_features.hpp"

#include <cmath>
#include <cstdlib>
#include <string>

#include "aquavis/error.hpp"

namespace aquavis::reference::siam {

namespace {

constexpr int kOne = 1 << AQV_SIAM_FRAC_BITS;
constexpr int kBinCos[8] = {AQV_SIAM_BIN_COS};
constexpr int kBinSin[8] = {AQV_SIAM_BIN_SIN};

// Per channel samples of one crop, (S + 2) x (S + 2) with a one-sample border for the gradients.
struct CropSamples {
  int side = 0, channels = 1;
  std::vector<int> values;  // [y][x][c]
  int at(int i, int j, int c) const { return values[(std::size_t(i + 1) * std::size_t(side) + std::size_t(j + 1)) * std::size_t(channels) + std::size_t(c)]; }
  int grey(int i, int j) const {
    if (channels == 1) return at(i, j, 0);
    return (29 * at(i, j, 0) + 150 * at(i, j, 1) + 77 * at(i, j, 2) + 128) >> 8;
  }
};

CropSamples sample_crop(ConstImageView frame, const CropWindow& crop, FillColour fill, int S) {
  const int w = frame.desc.width, h = frame.desc.height, ch = frame.desc.channels;
  CropSamples out;
  out.side = S + 2;
  out.channels = ch;
  out.values.resize(std::size_t(out.side) * std::size_t(out.side) * std::size_t(ch));
  auto pixel = [&](int x, int y, int c) -> int {
    if (x < 0 || y < 0 || x >= w || y >= h) return fill[std::size_t(c)];
    return frame.row(y)[x * ch + c];
  };
  std::size_t o = 0;
  for (int i = -1; i <= S; ++i) {
    const std::int32_t py = crop.y0 + i * crop.step_y;
    const int y = py >> AQV_SIAM_FRAC_BITS, fy = py & (kOne - 1);  // arithmetic shift: floor
    for (int j = -1; j <= S; ++j) {
      const std::int32_t px = crop.x0 + j * crop.step_x;
      const int x = px >> AQV_SIAM_FRAC_BITS, fx = px & (kOne - 1);
      for (int c = 0; c < ch; ++c, ++o) {
        const int top = pixel(x, y, c) * (kOne - fx) + pixel(x + 1, y, c) * fx;
        const int bottom = pixel(x, y + 1, c) * (kOne - fx) + pixel(x + 1, y + 1, c) * fx;
        out.values[o] = (top * (kOne - fy) + bottom * fy + (1 << 15)) >> 16;
      }
    }
  }
  return out;
}

// The orientation bin of gradient (dx, dy): folded into [0, 180) degrees, then boundaries passed.
int orientation_bin(int dx, int dy) {
  if (dy < 0 || (dy == 0 && dx < 0)) {
    dx = -dx;
    dy = -dy;
  }
  int bin = 0;
  for (int k = 0; k < 8; ++k) bin += kBinCos[k] * dy - kBinSin[k] * dx > 0 ? 1 : 0;
  return bin;
}

}  // namespace

CropWindow crop_around(double cx, double cy, double w, double h, int cells) {
  const double S = double(cells) * AQV_SIAM_CELL;
  const double sx = w / S, sy = h / S;
  CropWindow c;
  c.step_x = std::int32_t(std::lround(sx * kOne));
  c.step_y = std::int32_t(std::lround(sy * kOne));
  c.x0 = std::int32_t(std::lround((cx - w / 2 + sx / 2) * kOne));
  c.y0 = std::int32_t(std::lround((cy - h / 2 + sy / 2) * kOne));
  return c;
}

FillColour mean_colour(ConstImageView frame) {
  check_view(frame, "siam frame");
  const int ch = frame.desc.channels;
  std::array<std::uint64_t, 3> sum{};
  for (int y = 0; y < frame.desc.height; ++y)
    for (int x = 0; x < frame.desc.width; ++x)
      for (int c = 0; c < ch; ++c) sum[std::size_t(c)] += frame.row(y)[x * ch + c];
  const std::uint64_t n = frame.desc.pixels();
  FillColour fill{};
  for (int c = 0; c < ch; ++c) fill[std::size_t(c)] = std::uint8_t((sum[std::size_t(c)] + n / 2) / n);
  return fill;
}

std::vector<float> crop_features(ConstImageView frame, const std::vector<CropWindow>& crops, FillColour fill, int cells) {
  check_view(frame, "siam frame");
  if (frame.desc.format != PixelFormat::u8 || (frame.desc.channels != 1 && frame.desc.channels != 3))
    throw Error(ErrorKind::invalid_argument, "siam features need an 8-bit grey or B,G,R frame, got " + to_string(frame.desc));
  if (cells < 1) throw Error(ErrorKind::invalid_argument, "siam features: cells " + std::to_string(cells) + " < 1");
  if (crops.empty()) throw Error(ErrorKind::invalid_argument, "siam features: no crops");
  const int S = cells * AQV_SIAM_CELL;
  const std::size_t plane = std::size_t(cells) * std::size_t(cells);
  std::vector<float> out(crops.size() * AQV_SIAM_CHANNELS * plane);
  for (std::size_t n = 0; n < crops.size(); ++n) {
    const CropSamples s = sample_crop(frame, crops[n], fill, S);
    float* maps = out.data() + n * AQV_SIAM_CHANNELS * plane;
    for (int cy = 0; cy < cells; ++cy)
      for (int cx = 0; cx < cells; ++cx) {
        int bins[AQV_SIAM_ORIENTATIONS] = {};
        int grey = 0, red_green = 0, yellow_blue = 0;
        for (int i = cy * AQV_SIAM_CELL; i < (cy + 1) * AQV_SIAM_CELL; ++i)
          for (int j = cx * AQV_SIAM_CELL; j < (cx + 1) * AQV_SIAM_CELL; ++j) {
            const int dx = s.grey(i, j + 1) - s.grey(i, j - 1), dy = s.grey(i + 1, j) - s.grey(i - 1, j);
            bins[orientation_bin(dx, dy)] += std::abs(dx) + std::abs(dy);
            grey += s.grey(i, j);
            if (s.channels == 3) {
              red_green += s.at(i, j, 2) - s.at(i, j, 1);
              yellow_blue += s.at(i, j, 2) + s.at(i, j, 1) - 2 * s.at(i, j, 0);
            }
          }
        int total = 0;
        for (int b : bins) total += b;
        const float norm = float(total) + AQV_SIAM_GRADIENT_EPS;
        const std::size_t cell = std::size_t(cy) * std::size_t(cells) + std::size_t(cx);
        for (int b = 0; b < AQV_SIAM_ORIENTATIONS; ++b) maps[std::size_t(b) * plane + cell] = float(bins[b]) / norm;
        constexpr float kCellLevels = float(AQV_SIAM_CELL * AQV_SIAM_CELL) * 255.0f;
        maps[AQV_SIAM_GREY_CHANNEL * plane + cell] = float(grey) / kCellLevels;
        maps[AQV_SIAM_RG_CHANNEL * plane + cell] = float(red_green) / kCellLevels;
        maps[AQV_SIAM_YB_CHANNEL * plane + cell] = float(yellow_blue) / (2.0f * kCellLevels);
      }
  }
  return out;
}

}  // namespace aquavis::reference::siam
