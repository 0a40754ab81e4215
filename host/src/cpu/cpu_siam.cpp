#include "cpu_siam.hpp"

#include <algorithm>

#include "../core/backends.hpp"
#include "aquavis/error.hpp"
#include "cpu_threads.hpp"

namespace aquavis {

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
  explicit CpuXCorr(const reference::XCorrPlan& plan) : plan_(plan) { reference::validate(plan); }
  void enqueue(Stream&, const DeviceTensor& templ, const DeviceTensor& search, DeviceTensor& out) override {
    check_tensors(templ, search, out);
    const reference::TensorShape ts = plan_.template_shape(), os = plan_.output_shape();
    const int th = plan_.template_height, tw = plan_.template_width, sh = plan_.search_height, sw = plan_.search_width;
    const int C = plan_.channels, oh = os.height, ow = os.width;
    const bool up = plan_.mode == reference::XCorrMode::up_channel;
    const float* t = as_cpu(templ).values.data();
    const float* s = as_cpu(search).values.data();
    float* o = as_cpu(out).values.data();
    const long long planes = (long long)os.count * os.channels;
    auto plane = [&](long long p) {
      const int n = int(p / os.channels), k = int(p % os.channels);
      const int tn = plan_.shared_template ? 0 : n;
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
      cpu::run_tasks(int(planes), [&](int p) { plane(p); });
    } else {
      for (long long p = 0; p < planes; ++p) plane(p);
    }
  }
  const reference::XCorrPlan& plan() const override { return plan_; }

 private:
  reference::XCorrPlan plan_;
};

class CpuSiamFeatures final : public SiamFeatures {
 public:
  CpuSiamFeatures(const ImageDesc& frame, int cells, int max_crops, ConstImageView (*pixels_of)(const DeviceImage&))
      : frame_(frame), cells_(cells), max_crops_(max_crops), pixels_of_(pixels_of) {
    validate_siam_features_plan(frame, cells, max_crops);
  }
  void enqueue(Stream&, const DeviceImage& frame, const std::vector<reference::siam::CropWindow>& crops,
               reference::siam::FillColour fill, DeviceTensor& out) override {
    check_call(frame, crops.size(), out);
    const std::vector<float> maps = reference::siam::crop_features(pixels_of_(frame), crops, fill, cells_);
    std::copy(maps.begin(), maps.end(), as_cpu(out).values.begin());
  }
  ImageDesc frame_desc() const override { return frame_; }
  int cells() const override { return cells_; }
  int max_crops() const override { return max_crops_; }

 private:
  ImageDesc frame_;
  int cells_, max_crops_;
  ConstImageView (*pixels_of_)(const DeviceImage&);
};

}  // namespace

std::unique_ptr<CrossCorrelation> make_cpu_xcorr(const reference::XCorrPlan& plan) { return std::make_unique<CpuXCorr>(plan); }
std::unique_ptr<SiamFeatures> make_cpu_siam_features(const ImageDesc& frame, int cells, int max_crops,
                                                     ConstImageView (*pixels_of)(const DeviceImage&)) {
  return std::make_unique<CpuSiamFeatures>(frame, cells, max_crops, pixels_of);
}

}  // namespace aquavis
