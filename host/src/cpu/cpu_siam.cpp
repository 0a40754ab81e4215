#include "cpu_siam.hpp"

#include <algorithm>

#include "aquavis/error.hpp"
#include "aquavis/ops/cross_correlation.hpp"
#include "aquavis/ops/siam_features.hpp"
#include "cpu_device.hpp"
#include "cpu_threads.hpp"

namespace aquavis::cpu {

CpuTensor& as_cpu(DeviceTensor& tensor) {
  auto* p = dynamic_cast<CpuTensor*>(&tensor);
  if (!p) throw Error(ErrorKind::invalid_argument, "tensor belongs to another device than the CPU backend");
  return *p;
}
const CpuTensor& as_cpu(const DeviceTensor& tensor) { return as_cpu(const_cast<DeviceTensor&>(tensor)); }

namespace {

// Each output plane accumulates template weight x shifted search plane, row by row, so the inner loop
// runs along x over contiguous floats (GCC vectorises it). Summation order: channel, i, j -- not the
// reference's per-output order, hence the documented tolerance for non-integer inputs.
class CpuXCorr final : public CrossCorrelation {
 public:
  CpuXCorr(CpuDevice& device, const Spec& spec) : CrossCorrelation(spec), arena_(device.arena()) {}

 protected:
  void record(Stream&, const DeviceTensor& templ, const DeviceTensor& search, DeviceTensor& out) override {
    const reference::XCorrPlan& xcorr = plan();
    const reference::TensorShape ts = xcorr.template_shape(), os = xcorr.output_shape();
    const int th = xcorr.template_height, tw = xcorr.template_width, sh = xcorr.search_height, sw = xcorr.search_width;
    const int C = xcorr.channels, oh = os.height, ow = os.width;
    const bool up = xcorr.mode == reference::XCorrMode::up_channel;
    const float* t = as_cpu(templ).values.data();
    const float* s = as_cpu(search).values.data();
    float* o = as_cpu(out).values.data();
    const long long planes = (long long)os.count * os.channels;
    auto plane = [&](long long p) {
      const int n = int(p / os.channels), k = int(p % os.channels);
      const int tn = xcorr.shared_template ? 0 : n;
      float* acc = o + std::size_t(p) * std::size_t(oh * ow);
      std::fill(acc, acc + oh * ow, 0.0f);
      const int c_first = up ? 0 : k, c_last = up ? C : k + 1;
      for (int c = c_first; c < c_last; ++c) {
        const float* tp = t + (std::size_t(tn) * std::size_t(ts.channels) + std::size_t(up ? k * C + c : c)) * std::size_t(th * tw);
        const float* sp = s + (std::size_t(n) * std::size_t(C) + std::size_t(c)) * std::size_t(sh * sw);
        for (int i = 0; i < th; ++i)
          for (int j = 0; j < tw; ++j) {
            const float w = tp[i * tw + j];
            for (int y = 0; y < oh; ++y) {
              const float* row = sp + (y + i) * sw + j;
              float* dst = acc + y * ow;
              for (int x = 0; x < ow; ++x) dst[x] += w * row[x];
            }
          }
      }
    };
    // Small correlations stay on the calling thread (as with OpenMP's `if` before): below ~200k
    // multiply-adds a wake-up of a worker costs more than it saves.
    if (planes * oh * ow * th * tw * (up ? C : 1) > 200000) {
      run_tasks(arena_, int(planes), [&](int p) { plane(p); });
    } else {
      for (long long p = 0; p < planes; ++p) plane(p);
    }
  }

 private:
  Arena& arena_;
};

class CpuSiamFeatures final : public SiamFeatures {
 public:
  explicit CpuSiamFeatures(const Spec& spec) : SiamFeatures(spec) {}

 protected:
  void record(Stream&, const DeviceImage& frame, const std::vector<reference::siam::CropWindow>& crops,
              reference::siam::FillColour fill, DeviceTensor& out) override {
    const std::vector<float> maps = reference::siam::crop_features(as_cpu(frame).pixels.view(), crops, fill, cells());
    std::copy(maps.begin(), maps.end(), as_cpu(out).values.begin());
  }
};

}  // namespace

std::unique_ptr<CrossCorrelation> make(CpuDevice& device, const CrossCorrelation::Spec& spec) {
  return std::make_unique<CpuXCorr>(device, spec);
}
std::unique_ptr<SiamFeatures> make(CpuDevice&, const SiamFeatures::Spec& spec) { return std::make_unique<CpuSiamFeatures>(spec); }

}  // namespace aquavis::cpu
