// The reference (reference/downscale.cpp) walks f x f samples per output value through row lookups:
// 4% of the one-thread 320x240 CPU pipeline, as much as the GMM at 160x120. Here the f rows of a block
// row are first summed down the columns (a loop GCC vectorises), then f neighbouring column sums make
// one output value. Integer sums in any order are the same sums, so the result is the reference's.
#include "cpu_downscale.hpp"

#include <algorithm>
#include <cstring>

#include "aquavis/ops/downscale.hpp"
#include "aquavis/reference/downscale.hpp"
#include "cpu_device.hpp"

namespace aquavis::cpu {

DownscaleRunner::DownscaleRunner(const ImageDesc& input, int factor)
    : input_(input), output_(reference::downscaled_desc(input, factor)), factor_(factor) {
  column_sums_.resize(std::size_t(output_.width) * std::size_t(factor_) * std::size_t(output_.channels));
}

// The descs were checked by Downscale (host/src/ops/downscale.cpp).
void DownscaleRunner::run(ConstImageView src, ImageView dst) {
  const int f = factor_, channels = output_.channels;
  const std::size_t used = column_sums_.size();  // samples of a source row that are used
  const std::uint32_t count = std::uint32_t(f * f), half = count / 2;
  std::uint32_t* sums = column_sums_.data();
  for (int y = 0; y < output_.height; ++y) {
    std::fill(sums, sums + used, 0u);
    for (int dy = 0; dy < f; ++dy) {
      const std::uint8_t* row = src.row(y * f + dy);
      for (std::size_t i = 0; i < used; ++i) sums[i] += row[i];
    }
    std::uint8_t* out = dst.row(y);
    if (f == 2 && channels == 1) {  // the pipeline's grey detector: (a + b + 2) / 4 per pixel
      for (int x = 0; x < output_.width; ++x) out[x] = std::uint8_t((sums[2 * x] + sums[2 * x + 1] + half) / count);
      continue;
    }
    for (int x = 0; x < output_.width; ++x)
      for (int c = 0; c < channels; ++c) {
        std::uint32_t sum = 0;
        for (int dx = 0; dx < f; ++dx) sum += sums[std::size_t((x * f + dx) * channels + c)];
        out[x * channels + c] = std::uint8_t((sum + half) / count);
      }
  }
}

namespace {

class CpuDownscale final : public Downscale {
 public:
  explicit CpuDownscale(const Spec& spec) : Downscale(spec), runner_(spec.input, spec.factor) {}

 protected:
  void record(Stream&, const DeviceImage& src, DeviceImage& dst) override {
    runner_.run(as_cpu(src).pixels.view(), as_cpu(dst).pixels.view());
  }

 private:
  DownscaleRunner runner_;
};

}  // namespace

std::unique_ptr<Downscale> make(CpuDevice&, const Downscale::Spec& spec) { return std::make_unique<CpuDownscale>(spec); }

}  // namespace aquavis::cpu
