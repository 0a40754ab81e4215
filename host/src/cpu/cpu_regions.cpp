// The CPU backend's mask post-processing. Morphology is computed separably -- a 3x3 min (max) is the
// 1x3 min of the 3x1 mins, and repeating the edge pixel equals the reference's "ignore what is outside"
// because min(a, a) = a -- in rows the compiler vectorises, on the calling thread; the result is the
// reference's bit for bit (tests/parity/regions_parity_test.cpp). The labelling is the reference's own
// connected_regions (a sequential two-pass union-find); with mask_min_area its labels, which are 0 for
// the dropped regions, say which 255 pixels to clear (one more pass over the mask, no second labelling).
#include "cpu_regions.hpp"

#include <algorithm>
#include <vector>

#include "aquavis/error.hpp"
#include "aquavis/reference/regions.hpp"
#include "cpu_device.hpp"

namespace aquavis::cpu {
namespace {

template <bool Erode>
std::uint8_t pick(std::uint8_t a, std::uint8_t b) {
  return Erode ? std::min(a, b) : std::max(a, b);
}

// One 3x3 pass from `src` to `dst` (row-major, `w` bytes a row), through `rows` (h rows of scratch).
// One thread: a pass over the pipeline's 160x120 mask is a few microseconds, less than one wake-up of
// a worker, and its two OpenMP regions per pass were what stalled the detector on a loaded machine.
template <bool Erode>
void pass3x3(const std::uint8_t* src, std::uint8_t* dst, std::uint8_t* rows, int w, int h) {
  const std::size_t W = std::size_t(w);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* s = src + std::size_t(y) * W;
    std::uint8_t* r = rows + std::size_t(y) * W;
    if (w == 1) {
      r[0] = s[0];
      continue;
    }
    r[0] = pick<Erode>(s[0], s[1]);
    for (std::size_t x = 1; x + 1 < W; ++x) r[x] = pick<Erode>(pick<Erode>(s[x - 1], s[x]), s[x + 1]);
    r[W - 1] = pick<Erode>(s[W - 2], s[W - 1]);
  }
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* up = rows + std::size_t(y > 0 ? y - 1 : y) * W;
    const std::uint8_t* mid = rows + std::size_t(y) * W;
    const std::uint8_t* down = rows + std::size_t(y + 1 < h ? y + 1 : y) * W;
    std::uint8_t* d = dst + std::size_t(y) * W;
    for (std::size_t x = 0; x < W; ++x) d[x] = pick<Erode>(pick<Erode>(up[x], mid[x]), down[x]);
  }
}

}  // namespace

// The params and the descs were checked by MaskRegions (host/src/ops/mask_regions.cpp).
MaskRegionsRunner::MaskRegionsRunner(const RegionParams& params, const ImageDesc& mask) : params_(params), desc_(mask) {}

void MaskRegionsRunner::run(ImageView mask, const ConstImageView* roi) {
  const int w = desc_.width, h = desc_.height;
  const std::size_t W = std::size_t(w), n = desc_.pixels();
  std::vector<std::uint8_t>& a = work_[0];
  std::vector<std::uint8_t>& b = work_[1];
  std::vector<std::uint8_t>& rows = work_[2];
  for (auto& v : work_) v.resize(n);
  for (int y = 0; y < h; ++y) {
    std::uint8_t* dst = a.data() + std::size_t(y) * W;
    const std::uint8_t* m = mask.row(y);
    if (roi) {
      const std::uint8_t* r = roi->row(y);
      for (std::size_t x = 0; x < W; ++x) dst[x] = std::uint8_t(m[x] & r[x]);
    } else {
      std::copy_n(m, W, dst);
    }
  }
  for (char pass : params_.morphology) {
    if (pass == 'e') pass3x3<true>(a.data(), b.data(), rows.data(), w, h);
    else pass3x3<false>(a.data(), b.data(), rows.data(), w, h);
    std::swap(a, b);
  }
  for (int y = 0; y < h; ++y) std::copy_n(a.data() + std::size_t(y) * W, W, mask.row(y));
  last_.foreground_pixels = std::count(a.begin(), a.end(), std::uint8_t(255));  // before the filter below
  if (!params_.mask_min_area) {
    last_.regions = reference::connected_regions(mask, params_.min_area);
    return;
  }
  // mask_min_area: the labels of the kept regions are nonzero, those of the dropped ones 0 (as of the
  // background), so a 255 pixel with label 0 belongs to a dropped region.
  last_.regions = reference::connected_regions(mask, params_.min_area, &labels_);
  for (int y = 0; y < h; ++y) {
    std::uint8_t* m = mask.row(y);
    const int* l = labels_.data() + std::size_t(y) * W;
    for (std::size_t x = 0; x < W; ++x)
      if (m[x] == 255 && l[x] == 0) m[x] = 0;
  }
}

namespace {

class CpuMaskRegions final : public MaskRegions {
 public:
  explicit CpuMaskRegions(const Spec& spec) : MaskRegions(spec), runner_(spec.params, spec.mask) {}
  RegionList collect(Stream&) override { return runner_.last(); }

 protected:
  void record(Stream&, DeviceImage& mask, const DeviceImage* roi) override {
    if (roi) {
      const ConstImageView roi_view = as_cpu(*roi).pixels.view();
      runner_.run(as_cpu(mask).pixels.view(), &roi_view);
    } else {
      runner_.run(as_cpu(mask).pixels.view(), nullptr);
    }
  }

 private:
  MaskRegionsRunner runner_;
};

}  // namespace

std::unique_ptr<MaskRegions> make(CpuDevice&, const MaskRegions::Spec& spec) { return std::make_unique<CpuMaskRegions>(spec); }

}  // namespace aquavis::cpu
